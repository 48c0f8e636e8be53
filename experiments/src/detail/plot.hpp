#pragma once
// The experiments' pictures: gnuplot (Debian's gnuplot-nox) renders each
// PNG from a CSV the experiment wrote beside it; the script is kept too.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "midsize/sim/result.hpp"

namespace midsize::experiments::detail {

inline Result<bool> plot(const std::string& dir, const std::string& name, const std::string& body) {
  const std::filesystem::path script = std::filesystem::path(dir) / (name + ".gp");
  {
    std::ofstream out(script);
    out << "set terminal pngcairo size 800,560 font 'Sans,11'\nset output '" << name << ".png'\n"
        << "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
        << body;
    if (!out) return Error{"cannot write the plot script", script.string()};
  }
  const std::string command = "cd '" + dir + "' && gnuplot '" + name + ".gp' 2>&1";
  if (std::system(command.c_str()) != 0)
    return Error{"gnuplot failed on " + name + ".gp (install gnuplot-nox: scripts/bootstrap)", script.string()};
  return true;
}

inline std::string ni_sweep_script(const std::string& csv, const std::string& action) {
  return "set title 'Fig. 4.5 (" + action + "): error on the validation quarter against n_i'\n"
         "set xlabel 'examples per episode n_i (row)'\nset ylabel 'MAE (s)'\nset y2label 'training examples'\n"
         "set ytics nomirror\nset y2tics\n"
         "plot '" + csv + "' using 0:3:xtic(1) with linespoints lw 2 title 'MAE (s)', "
         "'' using 0:2 axes x1y2 with linespoints dt 2 title 'training examples'\n";
}

inline std::string scatter_script(const std::string& csv, const std::string& what) {
  return "set title 'Predicted against measured (" + what + ", test episodes)'\n"
         "set xlabel 'measured (s)'\nset ylabel 'predicted (s)'\nset size square\n"
         "plot '" + csv + "' using 2:3 with points pt 7 ps 0.5 title 'model tree', "
         "'' using 2:4 with points pt 6 ps 0.5 title 'analytic', x with lines lc rgb 'black' title 'ideal'\n";
}

inline std::string angle_script(const std::string& csv, bool polar) {
  if (!polar)
    return "set title 'Fig. 4.7: predicted time at dist 1.5 m, angle\\_to 0, v 0'\n"
           "set xlabel 'angle\\_at (deg)'\nset ylabel 'predicted time (s)'\n"
           "plot '" + csv + "' using 1:2 with lines lw 2 title 'model tree'\n";
  return "set title 'Fig. 4.7 (polar): predicted time against angle\\_at'\n"
         "set polar\nset angles degrees\nset size square\nunset xtics\nunset ytics\nset grid polar 30\n"
         "set border 0\nset raxis\n"
         "plot '" + csv + "' using 1:2 with lines lw 2 title 'predicted time (s)'\n";
}

inline std::string bars_script(const std::string& csv) {
  return "set title 'Fig. 4.3: error of goToPose models in three feature spaces'\n"
         "set style data histograms\nset style fill solid 0.6\nset boxwidth 0.7\nset ylabel 'MAE (s)'\n"
         "set yrange [0:*]\nplot '" + csv + "' using 3:xtic(1) title 'MAE (s)'\n";
}

inline std::string curve_script(const std::string& csv, bool all_ni) {
  if (!all_ni)
    return "set title 'Fig. 4.6 (a): error against episodes (n_i 20)'\nset logscale x\n"
           "set xlabel 'episodes n_e'\nset ylabel 'MAE (s)'\n"
           "plot '" + csv + "' using 1:6 with linespoints lw 2 title 'n_i 20'\n";
  return "set title 'Fig. 4.6 (b): error against n_e for every n_i'\nset logscale x\n"
         "set xlabel 'episodes n_e'\nset ylabel 'MAE (s)'\nset key outside right noenhanced\n"
         "plot for [c=2:12] '" + csv + "' using 1:c with linespoints title columnhead(c)\n";
}

inline std::string regions_script(const std::string& csv) {
  return "set title 'Fig. 4.8: predicted collisions of goToPose (goal pose at the origin, facing +x; robot facing it)'\n"
         "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset size ratio -1\nset palette defined (0 'forest-green', 1 'red')\n"
         "unset colorbox\n"
         "set object 1 circle at 0,0 size 0.12 fc rgb 'black' fs solid front\n"
         "set object 2 circle at 0.335,0 size 0.11 fc rgb 'orange' fs solid front\n"
         "set label 1 'goal pose (black), ball (orange)' at -2.9,2.8 front\n"
         "plot '" + csv + "' using 1:2:3 with points pt 5 ps 1.2 palette title 'red: Fail predicted'\n";
}

}  // namespace midsize::experiments::detail

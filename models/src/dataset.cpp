#include "midsize/models/dataset.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "detail/json_errors.hpp"
#include "detail/text.hpp"

namespace midsize::models {

using nlohmann::json;

void Dataset::add(std::span<const double> values, double target_value) {
  MIDSIZE_ASSERT(values.size() == features.size());
  x.insert(x.end(), values.begin(), values.end());
  y.push_back(target_value);
}

Dataset Dataset::subset(std::span<const std::size_t> indices) const {
  Dataset out;
  out.relation = relation;
  out.features = features;
  out.target = target;
  out.classes = classes;
  out.x.reserve(indices.size() * features.size());
  out.y.reserve(indices.size());
  for (std::size_t i : indices) out.add(row(i), y[i]);
  return out;
}

Result<Dataset> Dataset::project(const std::vector<std::string>& columns) const {
  std::vector<std::size_t> picked;
  for (const std::string& name : columns) {
    auto it = std::find(features.begin(), features.end(), name);
    if (it == features.end()) return Result<Dataset>::failure("no feature named '" + name + "'");
    picked.push_back(static_cast<std::size_t>(it - features.begin()));
  }
  Dataset out;
  out.relation = relation;
  out.features = columns;
  out.target = target;
  out.classes = classes;
  std::vector<double> values(picked.size());
  for (std::size_t i = 0; i < size(); ++i) {
    for (std::size_t c = 0; c < picked.size(); ++c) values[c] = at(i, picked[c]);
    out.add(values, y[i]);
  }
  return out;
}

Result<bool> Dataset::validate() const {
  if (features.empty()) return Result<bool>::failure("the dataset has no features");
  if (y.empty()) return Result<bool>::failure("the dataset is empty (no examples)");
  if (x.size() != y.size() * features.size())
    return Result<bool>::failure("the table is not rectangular: " + std::to_string(x.size()) +
                                 " values for " + std::to_string(y.size()) + " rows of " +
                                 std::to_string(features.size()));
  for (std::size_t i = 0; i < y.size(); ++i) {
    for (std::size_t j = 0; j < features.size(); ++j) {
      if (!std::isfinite(at(i, j)))
        return Result<bool>::failure("row " + std::to_string(i + 1) + ", feature '" + features[j] +
                                     "': not a finite number");
    }
    if (!std::isfinite(y[i]))
      return Result<bool>::failure("row " + std::to_string(i + 1) + ", target '" + target +
                                   "': not a finite number");
    if (nominal() && (y[i] < 0 || y[i] >= static_cast<double>(classes.size()) ||
                      y[i] != std::floor(y[i])))
      return Result<bool>::failure("row " + std::to_string(i + 1) + ": class index " +
                                   detail::format_number(y[i]) + " is not one of the " +
                                   std::to_string(classes.size()) + " classes");
  }
  return true;
}

std::string to_json(const Dataset& data) {
  json rows = json::array();
  for (std::size_t i = 0; i < data.size(); ++i) {
    json r = json::array();
    for (double v : data.row(i)) r.push_back(v);
    r.push_back(data.y[i]);
    rows.push_back(std::move(r));
  }
  json doc = {{"format", "midsize-dataset"}, {"version", 1},          {"relation", data.relation},
              {"features", data.features},   {"target", data.target}, {"classes", data.classes},
              {"rows", std::move(rows)}};
  return doc.dump() + "\n";
}

Result<Dataset> dataset_from_json(std::string_view text, const std::string& file) {
  auto parsed = detail::parse_json(text, file);
  if (!parsed) return parsed.error();
  const json& doc = *parsed;
  detail::JsonReader r(file);
  Dataset out;
  if (!r.expect_format(doc, "midsize-dataset", 1)) return r.error();
  if (!r.string_field(doc, "relation", out.relation) ||
      !r.string_list(doc, "features", out.features) || !r.string_field(doc, "target", out.target) ||
      !r.string_list(doc, "classes", out.classes))
    return r.error();
  const json* rows = r.field(doc, "rows", json::value_t::array);
  if (!rows) return r.error();
  const std::size_t width = out.features.size() + 1;
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const json& row = (*rows)[i];
    const std::string where = "rows[" + std::to_string(i) + "]";
    if (!row.is_array() || row.size() != width)
      return Error{where + ": expected " + std::to_string(width) + " numbers (" +
                       std::to_string(out.features.size()) + " features and the target)",
                   file};
    for (std::size_t j = 0; j < width; ++j) {
      if (!row[j].is_number())
        return Error{where + "[" + std::to_string(j) + "]: not a number", file};
      const double v = row[j].get<double>();
      if (j + 1 < width) out.x.push_back(v);
      else out.y.push_back(v);
    }
  }
  if (auto ok = out.validate(); !ok) return Error{ok.error().reason, file};
  return out;
}

namespace {

std::string arff_name(const std::string& name) {
  const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
  if (plain) return name;
  std::string out = "'";
  for (char c : name) {
    if (c == '\'' || c == '\\') out += '\\';
    out += c;
  }
  return out + "'";
}

}  // namespace

std::string to_arff(const Dataset& data) {
  std::string out = "@relation " + arff_name(data.relation) + "\n\n";
  for (const std::string& f : data.features) out += "@attribute " + arff_name(f) + " numeric\n";
  out += "@attribute " + arff_name(data.target);
  if (data.nominal()) {
    out += " {";
    for (std::size_t c = 0; c < data.classes.size(); ++c) {
      if (c) out += ",";
      out += arff_name(data.classes[c]);
    }
    out += "}\n";
  } else {
    out += " numeric\n";
  }
  out += "\n@data\n";
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (double v : data.row(i)) out += detail::exact_number(v) + ",";
    if (data.nominal()) out += arff_name(data.classes[static_cast<std::size_t>(data.y[i])]);
    else out += detail::exact_number(data.y[i]);
    out += "\n";
  }
  return out;
}

Result<Dataset> dataset_from_arff(std::string_view text, const std::string& target,
                                  const std::string& file) {
  struct Attribute {
    std::string name;
    std::vector<std::string> values;  // empty: numeric
  };
  std::vector<Attribute> attributes;
  std::string relation = "imported";
  bool in_data = false;
  std::vector<std::vector<std::string>> cells;
  std::vector<int> cell_lines;
  int line_no = 0;
  for (std::string_view line : detail::lines(text)) {
    ++line_no;
    const std::string_view t = detail::trim(line);
    if (t.empty() || t.front() == '%') continue;
    if (!in_data) {
      const std::string head = detail::lower(std::string(t.substr(0, t.find_first_of(" \t"))));
      const std::string_view rest = detail::trim(t.substr(std::min(t.size(), head.size())));
      if (head == "@relation") {
        relation = detail::unquote(rest);
      } else if (head == "@attribute") {
        auto words = detail::split_arff_attribute(rest);
        if (!words) return Error{words.error().reason, file, line_no};
        Attribute a{words->first, {}};
        const std::string type = detail::lower(words->second);
        if (!type.empty() && type.front() == '{') {
          for (auto& v : detail::split_list(words->second.substr(1, words->second.size() - 2), ','))
            a.values.push_back(detail::unquote(v));
          if (a.values.empty())
            return Error{"attribute '" + a.name + "' has no values", file, line_no};
        } else if (type != "numeric" && type != "real" && type != "integer") {
          return Error{"attribute '" + a.name + "' is of type '" + words->second +
                           "'; only numeric attributes and a nominal target are read",
                       file, line_no};
        }
        attributes.push_back(std::move(a));
      } else if (head == "@data") {
        in_data = true;
      } else {
        return Error{"expected @relation, @attribute or @data, found '" + std::string(t) + "'",
                     file, line_no};
      }
      continue;
    }
    cells.push_back(detail::split_list(t, ','));
    cell_lines.push_back(line_no);
  }
  if (!in_data) return Error{"no @data section", file};
  if (attributes.size() < 2) return Error{"fewer than two attributes", file};
  std::size_t target_index = attributes.size() - 1;
  if (!target.empty()) {
    auto it = std::find_if(attributes.begin(), attributes.end(),
                           [&](const Attribute& a) { return a.name == target; });
    if (it == attributes.end()) return Error{"no attribute named '" + target + "'", file};
    target_index = static_cast<std::size_t>(it - attributes.begin());
  }
  Dataset out;
  out.relation = relation;
  out.target = attributes[target_index].name;
  out.classes = attributes[target_index].values;
  for (std::size_t a = 0; a < attributes.size(); ++a) {
    if (a == target_index) continue;
    if (!attributes[a].values.empty())
      return Error{"attribute '" + attributes[a].name + "' is nominal; only the target may be",
                   file};
    out.features.push_back(attributes[a].name);
  }
  std::vector<double> values;
  for (std::size_t r = 0; r < cells.size(); ++r) {
    const int at_line = cell_lines[r];
    if (cells[r].size() != attributes.size())
      return Error{"expected " + std::to_string(attributes.size()) + " values, found " +
                       std::to_string(cells[r].size()),
                   file, at_line};
    values.clear();
    double y = 0;
    for (std::size_t a = 0; a < attributes.size(); ++a) {
      const std::string cell = detail::unquote(cells[r][a]);
      if (!attributes[a].values.empty()) {
        auto it = std::find(attributes[a].values.begin(), attributes[a].values.end(), cell);
        if (it == attributes[a].values.end())
          return Error{"'" + cell + "' is not a value of '" + attributes[a].name + "'", file,
                       at_line};
        y = static_cast<double>(it - attributes[a].values.begin());
        continue;
      }
      auto v = detail::parse_number(cell);
      if (!v)
        return Error{"attribute '" + attributes[a].name + "': '" + cell +
                         "' is not a finite number (missing values '?' are not accepted)",
                     file, at_line};
      if (a == target_index) y = *v;
      else values.push_back(*v);
    }
    out.add(values, y);
  }
  if (auto ok = out.validate(); !ok) return Error{ok.error().reason, file};
  return out;
}

Result<Dataset> dataset_from_csv(std::string_view text, const std::string& target,
                                 const std::string& file) {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> row_lines;
  int line_no = 0;
  for (std::string_view line : detail::lines(text)) {
    ++line_no;
    const std::string_view t = detail::trim(line);
    if (t.empty() || t.front() == '#') continue;
    auto cells = detail::split_list(t, ',');
    if (header.empty()) {
      for (auto& c : cells) header.push_back(detail::unquote(c));
      continue;
    }
    if (cells.size() != header.size())
      return Error{"expected " + std::to_string(header.size()) + " columns, found " +
                       std::to_string(cells.size()),
                   file, line_no};
    rows.push_back(std::move(cells));
    row_lines.push_back(line_no);
  }
  if (header.size() < 2) return Error{"expected a header row with at least two columns", file, 1};
  std::size_t target_index = header.size() - 1;
  if (!target.empty()) {
    auto it = std::find(header.begin(), header.end(), target);
    if (it == header.end()) return Error{"no column named '" + target + "'", file, 1};
    target_index = static_cast<std::size_t>(it - header.begin());
  }
  Dataset out;
  out.relation = "imported";
  out.target = header[target_index];
  for (std::size_t c = 0; c < header.size(); ++c)
    if (c != target_index) out.features.push_back(header[c]);
  const bool nominal = std::any_of(rows.begin(), rows.end(), [&](const auto& r) {
    return !detail::parse_number(detail::unquote(r[target_index]));
  });
  std::vector<double> values;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    values.clear();
    double y = 0;
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::string cell = detail::unquote(rows[r][c]);
      if (c == target_index && nominal) {
        auto it = std::find(out.classes.begin(), out.classes.end(), cell);
        if (it == out.classes.end()) {
          out.classes.push_back(cell);
          it = out.classes.end() - 1;
        }
        y = static_cast<double>(it - out.classes.begin());
        continue;
      }
      auto v = detail::parse_number(cell);
      if (!v)
        return Error{"column '" + header[c] + "': '" + cell + "' is not a finite number", file,
                     row_lines[r]};
      if (c == target_index) y = *v;
      else values.push_back(*v);
    }
    out.add(values, y);
  }
  if (auto ok = out.validate(); !ok) return Error{ok.error().reason, file};
  return out;
}

std::string to_csv(const Dataset& data) {
  std::string out;
  for (const std::string& f : data.features) out += f + ",";
  out += data.target + "\n";
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (double v : data.row(i)) out += detail::exact_number(v) + ",";
    if (data.nominal()) out += data.classes[static_cast<std::size_t>(data.y[i])];
    else out += detail::exact_number(data.y[i]);
    out += "\n";
  }
  return out;
}

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{std::string("cannot open: ") + std::strerror(errno), path};
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return Error{std::string("cannot read: ") + std::strerror(errno), path};
  return s.str();
}

Result<bool> write_text_file(const std::string& path, std::string_view text) {
  const std::string temporary = path + ".partial";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Error{std::string("cannot create: ") + std::strerror(errno), temporary};
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int why = errno;
      ::close(fd);
      ::unlink(temporary.c_str());
      return Error{std::string("cannot write: ") + std::strerror(why), path};
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 || ::rename(temporary.c_str(), path.c_str()) != 0) {
    const int why = errno;
    ::unlink(temporary.c_str());
    return Error{std::string("cannot write: ") + std::strerror(why), path};
  }
  return true;
}

}  // namespace midsize::models

#pragma once
// Small text helpers of the models' file formats (ARFF, CSV, JSON errors).

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "midsize/sim/result.hpp"

namespace midsize::models::detail {

/// The lines of a text, without their line ends ("\n" or "\r\n").
std::vector<std::string_view> lines(std::string_view text);
std::string_view trim(std::string_view s);
std::string lower(std::string s);
/// Strips one pair of matching single or double quotes (and ARFF's backslash escapes).
std::string unquote(std::string_view s);
/// Splits at `separator` outside quotes; every piece trimmed.
std::vector<std::string> split_list(std::string_view s, char separator);
/// An ARFF attribute line's name (quoted or not) and its type text.
Result<std::pair<std::string, std::string>> split_arff_attribute(std::string_view rest);
/// A finite decimal number, the whole text; nullopt for anything else.
std::optional<double> parse_number(std::string_view s);
/// A number as people write it: up to 6 significant digits, no trailing zeros.
std::string format_number(double v);
/// A number that reads back to the same double (17 significant digits, shortest form).
std::string exact_number(double v);
/// A fixed number of decimals (tables, rule lists).
std::string fixed(double v, int decimals);

}  // namespace midsize::models::detail

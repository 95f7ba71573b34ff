#pragma once
// Comma-separated number lists of the command line ("-0.3,0.3", the numbers of a delay spec).
#include <functional>
#include <string>
#include <vector>

namespace ofbtune {

/// Parses "A,B,C" into numbers (std::stod; every item must be a whole number, no trailing text).
/// An empty `text` gives an empty list; an empty item ("1,", ",1", "1,,2") is a bad item. On the first bad item throws InputError with the message
/// `message(item)`, so that the caller names its flag or spec.
std::vector<double> ParseNumberList(const std::string& text,
                                    const std::function<std::string(const std::string& item)>& message);

}  // namespace ofbtune

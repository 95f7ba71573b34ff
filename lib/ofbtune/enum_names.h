#pragma once
// One table of names per enum class: ToString and the one parser of each enum are written on
// top of these two helpers, so every "unknown name" error lists the allowed names the same way.
#include <cstddef>
#include <string>

#include "ofbtune/error.h"

namespace ofbtune {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

/// The name of `value` (every value of the enum is in `names`).
template <typename E, std::size_t N>
const char* EnumToString(E value, const EnumName<E> (&names)[N]) {
  for (const auto& n : names)
    if (n.value == value) return n.name;
  return "?";
}

/// The value named `text` (exact match); throws InputError
/// "<where> = '<text>' is unknown (allowed: a, b, ...)".
template <typename E, std::size_t N>
E ParseEnum(const std::string& text, const EnumName<E> (&names)[N], const std::string& where) {
  std::string list;
  for (const auto& n : names) {
    if (text == n.name) return n.value;
    list += (list.empty() ? "" : ", ") + std::string(n.name);
  }
  throw InputError(where + " = '" + text + "' is unknown (allowed: " + list + ")");
}

}  // namespace ofbtune

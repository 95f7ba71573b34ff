#include "ofbtune/io/number_list.h"

#include <string>

#include "ofbtune/error.h"

namespace ofbtune {

std::vector<double> ParseNumberList(const std::string& text,
                                    const std::function<std::string(const std::string& item)>& message) {
  std::vector<double> out;
  if (text.empty()) return out;
  // Every comma separates two items, so "1," and ",1" hold an empty (bad) item.
  for (size_t begin = 0, end = 0; end != std::string::npos; begin = end + 1) {
    end = text.find(',', begin);
    const std::string item = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    bool ok = false;
    try {
      size_t used = 0;
      const double v = std::stod(item, &used);
      if (used == item.size()) {
        out.push_back(v);
        ok = true;
      }
    } catch (const std::exception&) {
    }
    if (!ok) throw InputError(message(item));
  }
  return out;
}

}  // namespace ofbtune

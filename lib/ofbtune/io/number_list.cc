#include "ofbtune/io/number_list.h"

#include <sstream>

#include "ofbtune/error.h"

namespace ofbtune {

std::vector<double> ParseNumberList(const std::string& text,
                                    const std::function<std::string(const std::string& item)>& message) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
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

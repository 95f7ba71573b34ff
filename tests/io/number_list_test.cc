#include <catch2/catch.hpp>

#include "ofbtune/error.h"
#include "ofbtune/io/number_list.h"

namespace {
std::vector<double> Parse(const std::string& text) {
  return ofbtune::ParseNumberList(text, [](const std::string& item) { return "bad item '" + item + "'"; });
}
}  // namespace

TEST_CASE("ParseNumberList reads comma-separated numbers", "[io]") {
  CHECK(Parse("").empty());
  CHECK(Parse("1") == std::vector<double>{1.0});
  CHECK(Parse("-0.3,0.3,1e3") == std::vector<double>{-0.3, 0.3, 1e3});
}

TEST_CASE("ParseNumberList refuses empty items, a trailing comma included", "[io]") {
  for (const char* text : {"1,", ",1", "1,,2", ",", "1,2,"}) {
    INFO(text);
    CHECK_THROWS_AS(Parse(text), ofbtune::InputError);
  }
  CHECK_THROWS_WITH(Parse("1,"), "bad item ''");
  CHECK_THROWS_WITH(Parse("1,x"), "bad item 'x'");
  CHECK_THROWS_WITH(Parse("1,2 "), "bad item '2 '");
}

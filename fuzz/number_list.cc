// Fuzzes the comma-separated number lists of the command line, ParseNumberList
// (lib/ofbtune/io/number_list.cc).
#include "fuzz_util.h"
#include "ofbtune/io/number_list.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ofbtune_fuzz::AcceptInputError([&] {
    const std::string text = ofbtune_fuzz::Text(data, size);
    const std::vector<double> v = ofbtune::ParseNumberList(text, [](const std::string& item) { return "bad " + item; });
    // Every item is one number, so there are never more numbers than commas + 1.
    size_t commas = 0;
    for (char c : text) commas += c == ',';
    if (v.size() > commas + 1) ofbtune_fuzz::Fail("more numbers than items");
  });
  return 0;
}

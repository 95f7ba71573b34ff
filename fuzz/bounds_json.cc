// Fuzzes the --bounds file parser of `ofbverify check`, ParseBoundsFile (lib/ofbtune/io/bounds_file.cc).
#include "ofbtune/io/bounds_file.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ofbtune_fuzz::AcceptInputError([&] { ofbtune::ParseBoundsFile(ofbtune_fuzz::Text(data, size), "fuzz.json"); });
  return 0;
}

// Fuzzes the --bounds file parser of `ofbverify check`, ParseBoundsFile (verify/bounds_file.cc).
#include "bounds_file.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ofbtune_fuzz::AcceptInputError([&] { ofbverify::ParseBoundsFile(ofbtune_fuzz::Text(data, size), "fuzz.json"); });
  return 0;
}

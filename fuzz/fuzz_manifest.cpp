// libFuzzer harness of the batch manifest parser (readManifest, `humanfit register
// --manifest`): each input is written to a manifest file and read, and a shard is selected.
// Reading may fail only with humanfit::Error; output folder names are unique.

#include <cstddef>
#include <cstdint>
#include <set>

#include "fuzz_input_file.h"
#include "humanfit/core/error.h"
#include "humanfit/registration/batch.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".txt");
  try {
    const std::vector<humanfit::BatchItem> items = humanfit::readManifest(path, "fuzz_out");
    std::set<std::string> folders;
    for (const humanfit::BatchItem& item : items) {
      if (!folders.insert(item.output_dir).second) __builtin_trap();
    }
    humanfit::selectShard(items, humanfit::Shard{1, 3});
  } catch (const humanfit::Error&) {
  }
  return 0;
}

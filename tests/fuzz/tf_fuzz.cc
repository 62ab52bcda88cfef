// Fuzz target: the transfer-function parser. Valid output must round-trip through JSON.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "volume/transfer_function.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto tf = vol::ParseTransferFunction(std::string(reinterpret_cast<const char*>(data), size));
  if (tf.ok()) {
    auto back = vol::ParseTransferFunction(vol::TransferFunctionToJson(*tf));
    if (!back.ok() || !(back.value() == tf.value())) std::abort();
  }
  return 0;
}

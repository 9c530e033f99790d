// The TOML parameters: any text is refused with a ParameterError or read; what is read
// must print and read back to the same parameters (the file `params` writes is the file
// every command reads).

#include <cstdio>
#include <cstdlib>
#include <string>

#include "burrow/params/parameters_io.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text{reinterpret_cast<const char*>(data), size};
  burrow::fuzz::accept_user_errors([&] {
    const burrow::Parameters read = burrow::parameters_from_toml(text, "fuzz.toml");
    const std::string printed = burrow::parameters_to_toml(read);
    const burrow::Parameters reread = burrow::parameters_from_toml(printed, "printed");
    if (!(reread == read)) {
      std::fprintf(stderr, "parameters do not survive a round trip through:\n%s\n",
                   printed.c_str());
      std::abort();
    }
  });
  return 0;
}

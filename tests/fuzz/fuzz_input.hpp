#pragma once
// libFuzzer glue shared by the targets: every parser of outside data reads a file, so each input is written
// to a private scratch file first (one per process: libFuzzer's -jobs / -workers run separate processes).
// sp::Error and other std::exceptions are the parsers' documented answer to bad input and are swallowed;
// a crash, a sanitizer report, a leak or a hang is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace sp::fuzz {

// In /dev/shm when there is one: rewriting a file on a disk file system costs milliseconds an input (ext4
// flushes a truncated-and-rewritten file on close), tmpfs microseconds.
inline std::string scratch_file(const char* target) {
  const std::filesystem::path dir =
      std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
  static const std::string path = (dir / (std::string("sp_fuzz_") + target + "_" + std::to_string(::getpid()))).string();
  return path;
}

inline const std::string& write_input(const char* target, const std::uint8_t* data, std::size_t size) {
  static std::string path;
  path = scratch_file(target);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();  // the fuzzer cannot work without its scratch file
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace sp::fuzz

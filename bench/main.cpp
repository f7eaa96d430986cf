// fluidcast-bench: runs one of the benchmark programs installed beside it.
//   fluidcast-bench sph --json        ->  sph/fluidcast-bench-sph --json
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

std::filesystem::path self_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path();
}

int usage(const std::filesystem::path& dir) {
  std::printf("usage: fluidcast-bench <benchmark> [options]   (<benchmark> --help for its options)\n\n"
              "benchmarks found beside this program:\n");
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.rfind("fluidcast-bench-", 0) == 0) names.push_back(name.substr(16));
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  for (const auto& n : names) std::printf("  %s\n", n.c_str());
  if (names.empty()) std::printf("  (none)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const auto dir = self_dir();
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") return usage(dir);
  // Each benchmark is built in its own folder (bench/<name>/); a flat layout works too.
  const std::string exe = "fluidcast-bench-" + std::string(argv[1]);
  auto program = dir / argv[1] / exe;
  if (!std::filesystem::exists(program)) program = dir / exe;
  if (!std::filesystem::exists(program)) {
    std::fprintf(stderr, "fluidcast-bench: unknown benchmark '%s'\n\n", argv[1]);
    return usage(dir);
  }
  std::vector<char*> args;
  std::string path = program.string();
  args.push_back(path.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(path.c_str(), args.data());
  std::perror("fluidcast-bench: exec");
  return 1;
}

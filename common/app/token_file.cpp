#include "app/token_file.hpp"

#include <fstream>
#include <stdexcept>

namespace fluidcast::app {

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("token file '" + path + "': cannot be opened");
  std::string line;
  std::getline(in, line);
  const auto first = line.find_first_not_of(" \t\r\n");
  const auto last = line.find_last_not_of(" \t\r\n");
  if (first == std::string::npos)
    throw std::runtime_error("token file '" + path + "': its first line holds no token");
  return line.substr(first, last - first + 1);
}

}  // namespace fluidcast::app

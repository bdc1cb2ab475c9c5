#include "cluster/protocol.hpp"

#include <cstring>
#include <stdexcept>

namespace dem::cluster {

std::string encode_progress(const Progress& p) {
  std::string out(24, '\0');
  std::memcpy(out.data(), &p.x, 8);
  std::memcpy(out.data() + 8, &p.stress, 8);
  std::memcpy(out.data() + 16, &p.failures, 8);
  return out;
}

Progress decode_progress(std::string_view bytes) {
  if (bytes.size() != 24) throw std::runtime_error("cluster: a progress message of " + std::to_string(bytes.size()) + " bytes (24 expected)");
  Progress p;
  std::memcpy(&p.x, bytes.data(), 8);
  std::memcpy(&p.stress, bytes.data() + 8, 8);
  std::memcpy(&p.failures, bytes.data() + 16, 8);
  return p;
}

std::string encode_file(std::string_view relative_path, std::string_view content) {
  const std::uint64_t n = relative_path.size();
  std::string out(8, '\0');
  std::memcpy(out.data(), &n, 8);
  out.append(relative_path);
  out.append(content);
  return out;
}

std::pair<std::string, std::string> decode_file(std::string_view bytes) {
  std::uint64_t n = 0;
  if (bytes.size() < 8) throw std::runtime_error("cluster: a file message shorter than its header");
  std::memcpy(&n, bytes.data(), 8);
  if (n > bytes.size() - 8) throw std::runtime_error("cluster: a file message whose name runs past its end");
  return {std::string(bytes.substr(8, n)), std::string(bytes.substr(8 + n))};
}

}  // namespace dem::cluster

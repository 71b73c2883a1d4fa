#include "pitlab/core/rng.hpp"

namespace pitlab {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // offset basis
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

std::uint64_t derive_seed(std::uint64_t base_seed, std::string_view stream) {
  return splitmix64(splitmix64(base_seed) ^ fnv1a64(stream));
}

}  // namespace pitlab

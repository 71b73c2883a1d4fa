// Seeded randomness. There is no global generator: every stage gets its own generator from the
// study seed and a stream name, so adding a random draw in one stage never changes another's
// numbers, and a report's seed reproduces every run exactly.
//
// Draws are made in separate statements (or braced lists, which C++ sequences left to right),
// never as several arguments of one call or operands of one expression: their order there is
// unspecified (gcc evaluates right to left, clang left to right), and the same seed gave a clang
// build other scenes and other noise. Where draws had been arguments, the statements keep the
// order gcc's builds used (the last argument first), so that the numbers published stand.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace pitlab {

using Rng = std::mt19937_64;

// A seed for the named stream: splitmix64 (Steele, Lea & Flood 2014) of the base seed mixed with the
// FNV-1a hash of the name. Stable across platforms and releases (it is part of the reproducibility
// promise: changing it changes every published number).
std::uint64_t derive_seed(std::uint64_t base_seed, std::string_view stream);

// The two published building blocks of derive_seed, exposed so their reference values can be tested:
// one output of SplitMix64 for state x (i.e. the mix of x + 0x9E3779B97F4A7C15), and 64-bit FNV-1a.
std::uint64_t splitmix64(std::uint64_t x);
std::uint64_t fnv1a64(std::string_view bytes);
inline Rng make_rng(std::uint64_t base_seed, std::string_view stream) { return Rng(derive_seed(base_seed, stream)); }

}  // namespace pitlab

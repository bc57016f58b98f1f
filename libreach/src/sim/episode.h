// SPDX-License-Identifier: Apache-2.0
// Internal to the simulators: what all Monte Carlo episodes share.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "reach/core/random.h"

#include "reach/model/kernel_operator.h"
#include "reach/problem/reach_avoid_problem.h"
#include "reach/sim/monte_carlo.h"
#include "reach/sim/verdict.h"

namespace reach::detail {

using reach::judge;  // reach/sim/verdict.h
using reach::Verdict;

/// SplitMix64 (Steele, Lea, Flood 2014): turns (seed, episode) into well-separated seeds.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// The generator of episode e: reproducible and independent of the order episodes run in.
inline std::mt19937_64 episode_generator(std::uint64_t seed, Index e) {
  return std::mt19937_64(splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(e))));
}

using reach::uniform01;  // core/random.h

/// The successor of kernel row `row` for a uniform draw v, or -1 if v falls in the row's deficit
/// (the mass that leaves the modelled domain). `buffer` holds rows the operator computes.
inline Index draw_successor(const KernelOperator& kernel, Index row, Real v, RowBuffer& buffer) {
  const RowView entries = kernel.row(row, buffer);
  Real cumulative = 0;
  for (std::size_t e = 0; e < entries.values.size(); ++e) {
    cumulative += entries.values[e];
    if (v < cumulative) return entries.columns[e];
  }
  return -1;
}

inline SimulationResult frequency(Index successes, Index episodes) {
  SimulationResult r;
  r.episodes = episodes;
  r.successes = successes;
  r.frequency = static_cast<Real>(successes) / static_cast<Real>(episodes);
  r.standard_error = std::sqrt(r.frequency * (1 - r.frequency) / static_cast<Real>(episodes));
  return r;
}

}  // namespace reach::detail

#pragma once

#include <cstdint>

// Seeds of the radio's random streams, derived from RadioOptions::seed with SplitMix64 so that
// each (step, array) noise stream is independent of the others and of the thread that draws
// it: results do not depend on the number of OpenMP threads.
namespace canyon::radio {

inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

enum RadioStream : std::uint64_t { kNoiseStream = 1, kClockStream = 2, kSearchStream = 3 };

/// Seed of the measurement noise of `step` at ego array `array`.
inline std::uint64_t noiseSeed(std::uint64_t radio_seed, std::int64_t step, int array) {
  const std::uint64_t base = splitMix64(splitMix64(radio_seed) ^ kNoiseStream);
  return splitMix64(splitMix64(base ^ static_cast<std::uint64_t>(step)) ^
                    static_cast<std::uint64_t>(array));
}

/// Seed of the acquisition search's noise of `step` at ego array `array`.
inline std::uint64_t searchSeed(std::uint64_t radio_seed, std::int64_t step, int array) {
  const std::uint64_t base = splitMix64(splitMix64(radio_seed) ^ kSearchStream);
  return splitMix64(splitMix64(base ^ static_cast<std::uint64_t>(step)) ^
                    static_cast<std::uint64_t>(array));
}

/// Seed of the receiver clock's initial error and drift.
inline std::uint64_t clockSeed(std::uint64_t radio_seed) {
  return splitMix64(splitMix64(radio_seed) ^ kClockStream);
}

}  // namespace canyon::radio

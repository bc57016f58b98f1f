// SPDX-License-Identifier: Apache-2.0
// How many threads a parallel loop uses: the one rule of the sweeps and the kernel builders.
#pragma once

namespace reach {

/// The most worker threads anything may ask for (SolverSettings::kMaxThreads is this).
inline constexpr int kMaxWorkerThreads = 1024;

/// Threads for `requested` (0 or less: all hardware threads); 1 when libreach was built without
/// OpenMP; at most address_space_thread_cap(). ArgumentError if `requested` exceeds
/// kMaxWorkerThreads.
int worker_threads(int requested);

/// The most threads RLIMIT_AS leaves room for (their stacks and malloc arenas within a quarter
/// of the limit, at least 1); kMaxWorkerThreads without a limit. worker_threads() applies it.
int address_space_thread_cap();

/// The calling thread's number inside a parallel region (0 outside one, or without OpenMP).
int worker_thread_id();

}  // namespace reach

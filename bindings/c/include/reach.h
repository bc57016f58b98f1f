// SPDX-License-Identifier: Apache-2.0
/* libreach C API (C99): stochastic reachability of discrete-time stochastic hybrid systems.
 *
 * For verification tools written in C or linking through C (docs/api.md). Everything the C++
 * library does with a problem is here: load and check a JSON spec (plugins found on a search
 * path), or build a problem from CSR arrays; solve it (threads, a progress callback that can
 * cancel); read V_k, mu_k and the diagnostics into caller buffers; Monte Carlo of the policy.
 *
 * Conventions:
 *  - Handles are opaque, made by a *_create / *_load / *_from_arrays function and released by
 *    the matching *_destroy (which accepts NULL). A handle of the wrong kind, or NULL where a
 *    handle is needed, gives REACH_ERROR_INVALID_ARGUMENT, never a crash.
 *  - Every function that can fail returns a reach_status. On failure nothing is written to the
 *    output arguments, and reach_last_error_message() says why (thread-local, kept until the
 *    next failing call on this thread). Spec errors also keep the file and JSON pointer.
 *  - No C++ exception crosses this interface and no bad input aborts the process.
 *  - Arrays are read during the call only; the library keeps its own copies.
 *  - States are numbered 0..n-1 in the spec's state order (docs/data-layout.md); values are
 *    probabilities in [0, 1].
 */
#ifndef REACH_H
#define REACH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define REACH_C_API_VERSION 1

/* Status codes. 3..8 are the `reach` command's exit codes for the same errors. */
typedef enum reach_status {
  REACH_OK = 0,
  REACH_ERROR_INTERNAL = 1,         /* an unexpected failure (a bug: please report it) */
  REACH_ERROR_INVALID_ARGUMENT = 2, /* NULL, a handle of the wrong kind, sizes that do not match */
  REACH_ERROR_SPEC = 3,             /* the spec is malformed: file, JSON pointer, expectation */
  REACH_ERROR_MODEL = 4,            /* a row sums to more than 1, p_K > p_K', a bad policy ... */
  REACH_ERROR_UNSUPPORTED = 5,      /* the solver cannot handle this problem, stage not stored */
  REACH_ERROR_IO = 6,               /* a file could not be read */
  REACH_ERROR_PLUGIN = 7,           /* a plugin could not be found or loaded */
  REACH_ERROR_EXTERNAL = 8,         /* a system outside libreach failed (a plugin's device) */
  REACH_ERROR_DEVICE = 8,           /* deprecated: the same status as REACH_ERROR_EXTERNAL */
  REACH_ERROR_CANCELLED = 9,        /* the progress callback asked to stop */
  REACH_ERROR_OUT_OF_MEMORY = 10
} reach_status;

typedef enum reach_objective {
  REACH_OBJECTIVE_REACH_AVOID = 0, /* reach target while in safe */
  REACH_OBJECTIVE_REACH = 1,       /* reach target (safe = everything; pass safe = NULL) */
  REACH_OBJECTIVE_SAFETY = 2       /* stay in safe at k = 0..N (pass target = NULL) */
} reach_objective;

typedef enum reach_direction { REACH_SUP = 0, REACH_INF = 1 } reach_direction;

typedef struct reach_problem reach_problem;
typedef struct reach_settings reach_settings;
typedef struct reach_result reach_result;

/* "0.2.0": the library's version (docs/api.md explains what changes the SONAME). */
const char* reach_version(void);
/* The name of a status ("REACH_ERROR_SPEC"). */
const char* reach_status_name(reach_status status);

/* The last failure on this thread: message (the full text), the spec file and JSON pointer (""
 * unless it was a spec error), and its status. "" and REACH_OK if nothing has failed yet. */
const char* reach_last_error_message(void);
const char* reach_last_error_file(void);
const char* reach_last_error_pointer(void);
reach_status reach_last_error_status(void);

/* ---- problems ---------------------------------------------------------------------------- */

/* Reads and builds the spec at `path`. Plugins the spec names are searched first in
 * `plugin_path` (directories separated by ':'; NULL or "" for none), then as the `reach`
 * command does (REACH_PLUGIN_PATH, the installed plugins). */
reach_status reach_problem_load(const char* path, const char* plugin_path, reach_problem** out);
/* As reach_problem_load, for a bounds solve (`reach solve --bounds`, docs/bounds.md): the
 * problem is solved by the interval_bounds solver whatever the spec names, and its results hold
 * guaranteed lower and upper bounds on the continuous system's value (reach_result_bounds).
 * Grid models only: REACH_ERROR_SPEC otherwise, with the reason. */
reach_status reach_problem_load_bounds(const char* path, const char* plugin_path,
                                       reach_problem** out);
/* Reads the spec and builds everything but the kernel (`reach check`): REACH_OK if valid. */
reach_status reach_problem_check(const char* path, const char* plugin_path);

/* A kernel in CSR arrays with row groups (docs/data-layout.md):
 *   state s owns rows [row_group_start[s], row_group_start[s+1]), one per enabled action;
 *   row r is action row_action[r] (increasing within a group, < num_actions);
 *   row r has entries [row_start[r], row_start[r+1]) of (column, value), columns increasing.
 * Lengths: row_group_start num_states+1, row_action num_rows, row_start num_rows+1, column and
 * value num_nonzeros. The given sizes must agree with the offsets. */
typedef struct reach_csr_kernel {
  int64_t num_states;
  int64_t num_actions;
  int64_t num_rows;
  int64_t num_nonzeros;
  const int64_t* row_group_start;
  const uint32_t* row_action;
  const int64_t* row_start;
  const uint32_t* column;
  const double* value;
} reach_csr_kernel;

/* A covering function sequence p_k(x), k = 0..N.
 *   values == NULL: the constant `constant` (0 = empty set, 1 = every state) at every step;
 *   num_steps == 1: values[x], x < n, the same at every step;
 *   num_steps == N+1: values[k*n + x], shape (N+1, n) in C order. */
typedef struct reach_covering {
  const double* values;
  int64_t num_steps;
  double constant;
} reach_covering;

/* A problem from arrays. `target` is ignored (may be NULL) for safety, `safe` for reach. */
reach_status reach_problem_from_arrays(const reach_csr_kernel* kernel, const reach_covering* target,
                                       const reach_covering* safe, int64_t horizon,
                                       reach_objective objective, reach_direction direction,
                                       reach_problem** out);
void reach_problem_destroy(reach_problem* problem);

reach_status reach_problem_num_states(const reach_problem* problem, int64_t* out);
reach_status reach_problem_num_actions(const reach_problem* problem, int64_t* out);
reach_status reach_problem_horizon(const reach_problem* problem, int64_t* out);
/* Spec problems: the initial states of /report/initial_states (flat indices). `count` receives
 * how many there are; `states` (may be NULL when capacity is 0) receives up to `capacity`. */
reach_status reach_problem_initial_states(const reach_problem* problem, int64_t* states,
                                          int64_t capacity, int64_t* count);

/* ---- solving ----------------------------------------------------------------------------- */

/* Called after stage `stage` of `horizon` has been computed (stage counts down to 0). Return
 * nonzero to go on, 0 to cancel: the solve then returns REACH_ERROR_CANCELLED. */
typedef int (*reach_progress_fn)(int64_t stage, int64_t horizon, void* user_data);

/* Settings start as the library's defaults (all V_k and mu_k stored, 1 thread); a problem
 * loaded from a spec is solved with the spec's settings unless they are set here. */
reach_status reach_settings_create(reach_settings** out);
void reach_settings_destroy(reach_settings* settings);
/* threads: 0 = all hardware threads, at most 1024. Results do not depend on the number of
 * threads. */
reach_status reach_settings_set_threads(reach_settings* settings, int threads);
/* Which value functions the result keeps (the spec's "output": {"values": ...}). */
typedef enum reach_values {
  REACH_VALUES_ALL_STAGES = 0, /* V_0 .. V_N */
  REACH_VALUES_FIRST_STAGE = 1 /* V_0 only */
} reach_values;
reach_status reach_settings_set_values(reach_settings* settings, reach_values values);
/* store_policy = 0 keeps no policy (the spec's "output": {"policy": false}). */
reach_status reach_settings_set_policy(reach_settings* settings, int store_policy);
/* Deprecated (both at once): store_all_values = 0 is REACH_VALUES_FIRST_STAGE. */
reach_status reach_settings_set_store(reach_settings* settings, int store_all_values,
                                      int store_policy);
reach_status reach_settings_set_progress(reach_settings* settings, reach_progress_fn callback,
                                         void* user_data);

/* Solves `problem` (settings may be NULL). The solver runs on the calling thread (plus the
 * sweep's worker threads); the problem may be solved from several threads at once. */
reach_status reach_solve(const reach_problem* problem, const reach_settings* settings,
                         reach_result** out);
void reach_result_destroy(reach_result* result);

typedef struct reach_result_sizes {
  int64_t num_states;
  int64_t horizon;
  int64_t num_value_stages;  /* N+1, or 1 if only V_0 was stored */
  int64_t num_policy_stages; /* N, or 0 if no policy was stored */
} reach_result_sizes;
reach_status reach_result_get_sizes(const reach_result* result, reach_result_sizes* out);

/* V_k into buffer[0..num_states); `length` must equal num_states. */
reach_status reach_result_values(const reach_result* result, int64_t stage, double* buffer,
                                 int64_t length);
/* mu_k (action ids) into buffer[0..num_states), k < N. */
reach_status reach_result_policy(const reach_result* result, int64_t stage, uint32_t* buffer,
                                 int64_t length);

/* 1 in *out if the result holds bounds (a problem from reach_problem_load_bounds), else 0. */
reach_status reach_result_has_bounds(const reach_result* result, int* out);
/* The bounds at stage k: lower[x] <= the continuous system's optimal value from any point of
 * state x's cell <= upper[x] (the values of reach_result_values are the grid's). Both buffers
 * have `length` = num_states entries. REACH_ERROR_UNSUPPORTED if the result has no bounds. The
 * result's policy is the certified one (it attains lower for max problems, upper for min). */
reach_status reach_result_bounds(const reach_result* result, int64_t stage, double* lower,
                                 double* upper, int64_t length);

typedef struct reach_diagnostics {
  double max_row_deficit; /* largest 1 - row sum: mass leaving the domain, counted as failure */
  int64_t rows_with_deficit;
  double largest_clamp; /* largest |V - clamp(V, 0, 1)| before clamping */
  int64_t clamped_values;
  double solve_seconds;
} reach_diagnostics;
reach_status reach_result_diagnostics(const reach_result* result, reach_diagnostics* out);

typedef struct reach_simulation {
  int64_t episodes;
  int64_t successes;
  double frequency;
  double standard_error; /* sqrt(p(1-p)/episodes) */
} reach_simulation;
/* Monte Carlo of the result's optimal policy on the finite model from `initial_state`
 * (needs the policy stored). Reproducible for a given seed, whatever the thread count. */
reach_status reach_simulate(const reach_result* result, int64_t initial_state, int64_t episodes,
                            uint64_t seed, reach_simulation* out);

#ifdef __cplusplus
}
#endif

#endif /* REACH_H */

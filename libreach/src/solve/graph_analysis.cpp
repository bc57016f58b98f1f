// SPDX-License-Identifier: Apache-2.0
// The graph analysis of unbounded reach-avoid (solve/unbounded.h): the states of value 0 and 1,
// found without numbers (Baier and Katoen, Principles of Model Checking, Sec. 10.6; PRISM's
// prob0E/prob0A/prob1E/prob1A). Every step is a backward search over the reverse graph.
#include <deque>

#include "reverse_graph.h"

namespace reach {

namespace detail {

namespace {

// Prob0E: the states from which some policy reaches b (with positive probability) through a.
// `via` records the row through which each state was reached (an attractor policy).
std::vector<char> positive_sup(const TransitionKernel& k, const ReverseGraph& g,
                               std::span<const char> b, std::span<const char> a,
                               bool sink_is_target, std::vector<Index>& via) {
  const Index n = k.num_states();
  std::vector<char> reach(static_cast<std::size_t>(n), 0);
  std::deque<Index> queue;
  for (Index s = 0; s < n; ++s) {
    if (b[static_cast<std::size_t>(s)]) {
      reach[static_cast<std::size_t>(s)] = 1;
      queue.push_back(s);
    } else if (sink_is_target && a[static_cast<std::size_t>(s)]) {
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r)
        if (g.leaks[static_cast<std::size_t>(r)]) {
          reach[static_cast<std::size_t>(s)] = 1;
          via[static_cast<std::size_t>(s)] = r;
          queue.push_back(s);
          break;
        }
    }
  }
  g.search_backwards(queue, [&](Index r, Index s) {
    if (!a[static_cast<std::size_t>(s)] || reach[static_cast<std::size_t>(s)]) return false;
    reach[static_cast<std::size_t>(s)] = 1;
    via[static_cast<std::size_t>(s)] = r;
    return true;
  });
  return reach;
}

// Prob0A: the states from which every policy reaches b with positive probability.
// `avoid` records, for the others in a, a row that does not (the inf policy keeping 0).
std::vector<char> positive_inf(const TransitionKernel& k, const ReverseGraph& g,
                               std::span<const char> b, std::span<const char> a,
                               bool sink_is_target, std::vector<Index>& avoid) {
  const Index n = k.num_states();
  std::vector<char> reach(static_cast<std::size_t>(n), 0);
  std::vector<char> hit(static_cast<std::size_t>(k.num_rows()), 0);
  std::vector<Index> remaining(static_cast<std::size_t>(n), 0);
  std::deque<Index> queue;
  for (Index s = 0; s < n; ++s) {
    remaining[static_cast<std::size_t>(s)] = k.group_end(s) - k.group_begin(s);
    if (b[static_cast<std::size_t>(s)]) {
      reach[static_cast<std::size_t>(s)] = 1;
      queue.push_back(s);
      continue;
    }
    if (sink_is_target)
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r)
        if (g.leaks[static_cast<std::size_t>(r)]) {
          hit[static_cast<std::size_t>(r)] = 1;
          --remaining[static_cast<std::size_t>(s)];
        }
    if (a[static_cast<std::size_t>(s)] && remaining[static_cast<std::size_t>(s)] == 0) {
      reach[static_cast<std::size_t>(s)] = 1;
      queue.push_back(s);
    }
  }
  g.search_backwards(queue, [&](Index r, Index s) {
    if (hit[static_cast<std::size_t>(r)]) return false;
    hit[static_cast<std::size_t>(r)] = 1;
    if (!a[static_cast<std::size_t>(s)] || reach[static_cast<std::size_t>(s)] ||
        --remaining[static_cast<std::size_t>(s)] != 0)
      return false;
    reach[static_cast<std::size_t>(s)] = 1;
    return true;
  });
  for (Index s = 0; s < n; ++s)
    if (a[static_cast<std::size_t>(s)] && !reach[static_cast<std::size_t>(s)])
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r)
        if (!hit[static_cast<std::size_t>(r)]) {
          avoid[static_cast<std::size_t>(s)] = r;
          break;
        }
  return reach;
}

// Prob1E: the states from which some policy reaches b with probability 1 (a greatest fixed
// point of least fixed points). `via` records the row of the final attractor.
std::vector<char> certain_sup(const TransitionKernel& k, const ReverseGraph& g,
                              std::span<const char> b, std::span<const char> a, bool sink_is_target,
                              std::vector<char> u, std::vector<Index>& via) {
  const Index n = k.num_states();
  const auto cols = k.columns();
  std::vector<char> row_ok(static_cast<std::size_t>(k.num_rows()), 0);
  for (;;) {
    for (Index s = 0; s < n; ++s) {
      if (!a[static_cast<std::size_t>(s)] || !u[static_cast<std::size_t>(s)]) continue;
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r) {
        bool ok = sink_is_target || !g.leaks[static_cast<std::size_t>(r)];
        for (Index e = k.row_begin(r); ok && e < k.row_end(r); ++e)
          ok = u[cols[static_cast<std::size_t>(e)]] != 0;
        row_ok[static_cast<std::size_t>(r)] = ok;
      }
    }
    std::vector<char> reach(static_cast<std::size_t>(n), 0);
    std::deque<Index> queue;
    for (Index s = 0; s < n; ++s) {
      if (b[static_cast<std::size_t>(s)]) {
        reach[static_cast<std::size_t>(s)] = 1;
        queue.push_back(s);
      } else if (sink_is_target && a[static_cast<std::size_t>(s)] &&
                 u[static_cast<std::size_t>(s)]) {
        for (Index r = k.group_begin(s); r < k.group_end(s); ++r)
          if (row_ok[static_cast<std::size_t>(r)] && g.leaks[static_cast<std::size_t>(r)]) {
            reach[static_cast<std::size_t>(s)] = 1;
            via[static_cast<std::size_t>(s)] = r;
            queue.push_back(s);
            break;
          }
      }
    }
    g.search_backwards(queue, [&](Index r, Index s) {
      if (!a[static_cast<std::size_t>(s)] || !u[static_cast<std::size_t>(s)] ||
          reach[static_cast<std::size_t>(s)] || !row_ok[static_cast<std::size_t>(r)])
        return false;
      reach[static_cast<std::size_t>(s)] = 1;
      via[static_cast<std::size_t>(s)] = r;
      return true;
    });
    if (reach == u) return u;
    u = std::move(reach);
  }
}

// Prob1A: the states from which every policy reaches b with probability 1: those that cannot
// reach, through a, a state whose inf value is 0 (or the failure sink).
std::vector<char> certain_inf(const TransitionKernel& k, const ReverseGraph& g,
                              std::span<const char> a, bool sink_is_target,
                              const std::vector<char>& positive) {
  const Index n = k.num_states();
  std::vector<char> bad(static_cast<std::size_t>(n), 0);
  std::deque<Index> queue;
  for (Index s = 0; s < n; ++s) {
    bool is_bad = !positive[static_cast<std::size_t>(s)];
    if (!is_bad && !sink_is_target && a[static_cast<std::size_t>(s)])
      for (Index r = k.group_begin(s); r < k.group_end(s) && !is_bad; ++r)
        is_bad = g.leaks[static_cast<std::size_t>(r)] != 0;
    if (is_bad) {
      bad[static_cast<std::size_t>(s)] = 1;
      queue.push_back(s);
    }
  }
  g.search_backwards(queue, [&](Index, Index s) {
    if (!a[static_cast<std::size_t>(s)] || bad[static_cast<std::size_t>(s)]) return false;
    bad[static_cast<std::size_t>(s)] = 1;
    return true;
  });
  for (auto& x : bad)
    x = !x;
  return bad;
}

}  // namespace

ReachGraphAnalysis analyse(const TransitionKernel& k, const ReverseGraph& g,
                           std::span<const char> b, std::span<const char> a, Direction d,
                           bool sink_is_target) {
  const Index n = k.num_states();
  ReachGraphAnalysis out;
  out.witness_row.assign(static_cast<std::size_t>(n), -1);
  std::vector<char> positive, one;
  if (d == Direction::Sup) {
    std::vector<Index> attractor(static_cast<std::size_t>(n), -1);
    positive = positive_sup(k, g, b, a, sink_is_target, attractor);
    std::vector<Index> certain(static_cast<std::size_t>(n), -1);
    one = certain_sup(k, g, b, a, sink_is_target, positive, certain);
    for (Index s = 0; s < n; ++s)
      out.witness_row[static_cast<std::size_t>(s)] = one[static_cast<std::size_t>(s)]
                                                         ? certain[static_cast<std::size_t>(s)]
                                                         : attractor[static_cast<std::size_t>(s)];
  } else {
    positive = positive_inf(k, g, b, a, sink_is_target, out.witness_row);
    one = certain_inf(k, g, a, sink_is_target, positive);
  }
  out.value_class.resize(static_cast<std::size_t>(n));
  for (Index s = 0; s < n; ++s) {
    const auto i = static_cast<std::size_t>(s);
    ReachValueClass c = !positive[i] ? ReachValueClass::Zero
                        : one[i]     ? ReachValueClass::One
                                     : ReachValueClass::Maybe;
    out.value_class[i] = c;
    (c == ReachValueClass::Zero ? out.zero : c == ReachValueClass::One ? out.one : out.maybe)++;
  }
  return out;
}

}  // namespace detail

ReachGraphAnalysis analyse_unbounded_reach(const TransitionKernel& kernel,
                                           std::span<const char> target,
                                           std::span<const char> region, Direction direction,
                                           bool deficit_reaches_target) {
  REACH_THROW_UNLESS(static_cast<Index>(target.size()) == kernel.num_states() &&
                         static_cast<Index>(region.size()) == kernel.num_states(),
                     ModelError, "graph analysis: masks must have one entry per state");
  detail::ReverseGraph g(kernel);
  return detail::analyse(kernel, g, target, region, direction, deficit_reaches_target);
}

}  // namespace reach

#include "planning/tsp.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::plan {

namespace {

// Held-Karp: best[mask][j] = cheapest path from 0 through the nodes of `mask`
// (over nodes 1..n-1) ending at j.
TspSummary HeldKarp(const Eigen::MatrixXd& c, const ProgressCallback& progress) {
  const int n = static_cast<int>(c.rows());
  const int m = n - 1;
  const std::size_t states = std::size_t{1} << m;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> best(states * m, kInf);
  std::vector<std::int8_t> parent(states * m, -1);
  for (int j = 0; j < m; ++j) best[(std::size_t{1} << j) * m + j] = c(0, j + 1);
  for (std::size_t mask = 1; mask < states; ++mask) {
    if ((mask & 0xfff) == 0) ReportProgress(progress, {"tsp", mask, states});
    for (int j = 0; j < m; ++j) {
      if (!(mask >> j & 1)) continue;
      const double here = best[mask * m + j];
      if (here == kInf) continue;
      for (int k = 0; k < m; ++k) {
        if (mask >> k & 1) continue;
        const std::size_t next = (mask | (std::size_t{1} << k)) * m + k;
        const double cost = here + c(j + 1, k + 1);
        if (cost < best[next]) {
          best[next] = cost;
          parent[next] = static_cast<std::int8_t>(j);
        }
      }
    }
  }
  const std::size_t full = states - 1;
  int last = 0;
  double total = kInf;
  for (int j = 0; j < m; ++j) {
    const double cost = best[full * m + j] + c(j + 1, 0);
    if (cost < total) {
      total = cost;
      last = j;
    }
  }
  TspSummary s;
  std::size_t mask = full;
  for (int j = last; j >= 0;) {
    s.tour.push_back(j + 1);
    // -1 (none) or a node index below 20: a signed byte on purpose.
    const int p = parent[mask * m + j];  // NOLINT(bugprone-signed-char-misuse)
    mask &= ~(std::size_t{1} << j);
    j = p;
  }
  s.tour.push_back(0);
  std::reverse(s.tour.begin(), s.tour.end());
  s.cost = total;
  s.optimal = true;
  s.method = "held-karp";
  return s;
}

// Local search on a symmetric cost matrix `d` (the symmetric part of the
// input): 2-opt and Or-opt moves restricted to each node's nearest neighbours,
// on a cyclic tour (rotated so node 0 leads when done).
class LocalSearch {
 public:
  static constexpr int kNeighbours = 10;

  explicit LocalSearch(const Eigen::MatrixXd& d) : d_(d), n_(static_cast<int>(d.rows())) {
    const int k = std::min(kNeighbours, n_ - 1);
    neighbours_.resize(n_);
    for (int a = 0; a < n_; ++a) {
      std::vector<int> others;
      for (int b = 0; b < n_; ++b) {
        if (b != a) others.push_back(b);
      }
      std::partial_sort(others.begin(), others.begin() + k, others.end(),
                        [&](int x, int y) { return d(a, x) < d(a, y); });
      neighbours_[a].assign(others.begin(), others.begin() + k);
    }
  }

  // 2-opt and Or-opt until neither improves, looking first at the nodes in
  // `active` (all nodes when empty): don't-look bits, so that the search after
  // a kick only revisits the neighbourhood the kick changed.
  // Stops early, the tour still valid, when `deadline` passes.
  void Optimise(std::vector<int>& tour, std::chrono::steady_clock::time_point deadline,
                std::vector<int> active = {}) const {
    std::vector<int> pos(n_);
    Index(tour, pos);
    if (active.empty()) {
      active.resize(n_);
      std::iota(active.begin(), active.end(), 0);
    }
    std::vector<char> queued(n_, 0);
    std::vector<int> queue;
    for (const int a : active) {
      if (!queued[a]) queue.push_back(a), queued[a] = 1;
    }
    for (std::size_t moves = 0; !queue.empty(); ++moves) {
      if (moves % 256 == 255 && std::chrono::steady_clock::now() > deadline) break;
      const int a = queue.back();
      queue.pop_back();
      queued[a] = 0;
      std::vector<int> touched;
      if (TwoOptFrom(a, tour, pos, touched) || OrOptFrom(a, tour, pos, touched)) {
        for (const int t : touched) {
          if (!queued[t]) queue.push_back(t), queued[t] = 1;
        }
      }
    }
    std::rotate(tour.begin(), std::find(tour.begin(), tour.end(), 0), tour.end());
  }

 private:
  double D(int a, int b) const { return d_(a, b); }
  static void Index(const std::vector<int>& t, std::vector<int>& pos) {
    for (std::size_t i = 0; i < t.size(); ++i) pos[t[i]] = static_cast<int>(i);
  }
  int Next(const std::vector<int>& t, const std::vector<int>& pos, int a) const {
    return t[(pos[a] + 1) % n_];
  }
  int Prev(const std::vector<int>& t, const std::vector<int>& pos, int a) const {
    return t[(pos[a] + n_ - 1) % n_];
  }

  // Reverses the path b .. c (b after a, c before e), or the complement when it wraps.
  void Reverse(std::vector<int>& t, std::vector<int>& pos, int a, int b, int c, int e) const {
    if (pos[b] <= pos[c]) {
      std::reverse(t.begin() + pos[b], t.begin() + pos[c] + 1);
    } else {
      std::reverse(t.begin() + pos[e], t.begin() + pos[a] + 1);
    }
    Index(t, pos);
  }

  // Edges (a, succ a), (c, succ c) -> (a, c), (succ a, succ c); and the mirror
  // with predecessors. First improvement.
  bool TwoOptFrom(int a, std::vector<int>& t, std::vector<int>& pos,
                  std::vector<int>& touched) const {
    for (const bool forward : {true, false}) {
      for (const int c : neighbours_[a]) {
        const int b = forward ? Next(t, pos, a) : Prev(t, pos, a);
        const int e = forward ? Next(t, pos, c) : Prev(t, pos, c);
        if (D(a, b) <= D(a, c)) break;  // neighbours are sorted: no gain further out
        if (c == b || e == a) continue;
        if (D(a, c) + D(b, e) < D(a, b) + D(c, e) - 1e-12) {
          if (forward) {
            Reverse(t, pos, a, b, c, e);
          } else {
            Reverse(t, pos, e, c, b, a);  // the same move seen from the other side
          }
          touched = {a, b, c, e};
          return true;
        }
      }
    }
    return false;
  }

  // Moves the run of 1-3 nodes starting at `first` next to a near neighbour of
  // one of its ends, either way round.
  bool OrOptFrom(int first, std::vector<int>& t, std::vector<int>& pos,
                 std::vector<int>& touched) const {
    for (int len = 1; len <= 3 && len < n_ - 2; ++len) {
      const int i = pos[first];
      const int last = t[(i + len - 1) % n_];
      const int prev = t[(i + n_ - 1) % n_], next = t[(i + len) % n_];
      const double removed = D(prev, first) + D(last, next) - D(prev, next);
      auto inside = [&](int node) { return (pos[node] - i + n_) % n_ < len; };
      for (const int end : {first, last}) {
        for (const int c : neighbours_[end]) {
          if (inside(c)) continue;
          for (const int a : {Prev(t, pos, c), c}) {  // edges (pred c, c), (c, succ c)
            const int b = Next(t, pos, a);
            if (inside(a) || inside(b)) continue;
            const double forward = D(a, first) + D(last, b) - D(a, b);
            const double backward = D(a, last) + D(first, b) - D(a, b);
            if (std::min(forward, backward) < removed - 1e-12) {
              Move(t, i, len, a, backward < forward);
              Index(t, pos);
              touched = {first, last, prev, next, a, b};
              return true;
            }
          }
        }
      }
    }
    return false;
  }

  // Cuts the run of `len` nodes at position i (cyclic) and inserts it after `after`.
  static void Move(std::vector<int>& t, int i, int len, int after, bool reversed) {
    std::rotate(t.begin(), t.begin() + i, t.end());  // the run now leads
    std::vector<int> run(t.begin(), t.begin() + len);
    if (reversed) std::reverse(run.begin(), run.end());
    t.erase(t.begin(), t.begin() + len);
    const auto at = std::find(t.begin(), t.end(), after) - t.begin() + 1;
    t.insert(t.begin() + at, run.begin(), run.end());
  }

  const Eigen::MatrixXd& d_;
  int n_;
  std::vector<std::vector<int>> neighbours_;
};

std::vector<int> NearestNeighbour(const Eigen::MatrixXd& d, int first_after_start) {
  const int n = static_cast<int>(d.rows());
  std::vector<int> tour = {0};
  std::vector<bool> used(n, false);
  used[0] = true;
  if (first_after_start > 0 && first_after_start < n) {
    tour.push_back(first_after_start);
    used[first_after_start] = true;
  }
  while (static_cast<int>(tour.size()) < n) {
    int best = -1;
    for (int k = 0; k < n; ++k) {
      if (!used[k] && (best < 0 || d(tour.back(), k) < d(tour.back(), best))) best = k;
    }
    tour.push_back(best);
    used[best] = true;
  }
  return tour;
}

// Double bridge: A B C D -> A C B D with three random cut points after t[0];
// `ends` gets the nodes whose edges changed.
std::vector<int> Kick(const std::vector<int>& t, std::mt19937_64& rng, std::vector<int>& ends) {
  const int n = static_cast<int>(t.size());
  std::uniform_int_distribution<int> pick(1, n - 1);
  int cuts[3] = {pick(rng), pick(rng), pick(rng)};
  std::sort(cuts, cuts + 3);
  ends.clear();
  for (const int c : cuts) ends.insert(ends.end(), {t[c - 1], t[c]});
  ends.insert(ends.end(), {t[n - 1], t[0]});
  std::vector<int> out(t.begin(), t.begin() + cuts[0]);
  out.insert(out.end(), t.begin() + cuts[1], t.begin() + cuts[2]);
  out.insert(out.end(), t.begin() + cuts[0], t.begin() + cuts[1]);
  out.insert(out.end(), t.begin() + cuts[2], t.end());
  return out;
}

TspSummary IteratedLocalSearch(const Eigen::MatrixXd& c, const TspOptions& o,
                               std::chrono::steady_clock::time_point start) {
  const int n = static_cast<int>(c.rows());
  const Eigen::MatrixXd d = 0.5 * (c + c.transpose());
  const LocalSearch search(d);
  std::mt19937_64 rng(o.seed);
  const int kicks = o.kicks > 0 ? o.kicks : 10 * n;
  TspSummary best;
  best.cost = std::numeric_limits<double>::infinity();
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(o.time_limit_s));
  const auto out_of_time = [&] { return std::chrono::steady_clock::now() > deadline; };
  for (int r = 0; r < o.restarts && !(r > 0 && out_of_time()); ++r) {
    std::vector<int> tour =
        NearestNeighbour(d, r == 0 ? -1 : 1 + static_cast<int>(rng() % (n - 1)));
    search.Optimise(tour, deadline);
    double cost = TourCost(c, tour);
    for (int k = 0; k < kicks && !out_of_time(); ++k) {
      std::vector<int> ends;
      std::vector<int> candidate = Kick(tour, rng, ends);
      search.Optimise(candidate, deadline, ends);
      const double candidate_cost = TourCost(c, candidate);
      if (candidate_cost < cost - 1e-12) {
        tour = std::move(candidate);
        cost = candidate_cost;
      }
      if (k % 64 == 0) {
        ReportProgress(o.progress, {"tsp", static_cast<std::size_t>(r * kicks + k),
                                    static_cast<std::size_t>(o.restarts * kicks)});
      }
    }
    if (cost < best.cost) {
      best.cost = cost;
      best.tour = tour;
    }
  }
  best.method = "iterated-local-search";
  best.time_limit_reached = out_of_time();
  return best;
}

}  // namespace

std::string TspOptions::Check() const {
  if (exact_max_nodes < 1 || exact_max_nodes > 20) return "exact_max_nodes must be in [1, 20]";
  if (kicks < 0) return "kicks must not be negative";
  if (restarts < 1) return "restarts must be at least 1";
  if (!(time_limit_s > 0) || !std::isfinite(time_limit_s)) return "the time limit must be positive";
  return {};
}

double TourCost(const Eigen::MatrixXd& cost, const std::vector<int>& tour) {
  double total = 0;
  for (std::size_t i = 0; i < tour.size(); ++i) total += cost(tour[i], tour[(i + 1) % tour.size()]);
  return total;
}

TspSummary SolveTsp(const Eigen::MatrixXd& cost, const TspOptions& options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  if (cost.rows() != cost.cols() || cost.rows() == 0) {
    throw InputError("TSP cost matrix must be square and not empty");
  }
  if (!cost.allFinite() || cost.minCoeff() < 0) {
    throw InputError("TSP costs must be finite and not negative");
  }
  // Every tour's length is at most n times the largest cost: it must stay finite.
  if (!std::isfinite(cost.maxCoeff() * static_cast<double>(cost.rows()) * 2))
    throw InputError("TSP costs up to " + std::to_string(cost.maxCoeff()) + " over " +
                     std::to_string(cost.rows()) + " nodes overflow a tour's length");
  const auto start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(cost.rows());
  TspSummary s;
  if (n <= 3) {
    s.tour.resize(n);
    std::iota(s.tour.begin(), s.tour.end(), 0);
    if (n == 3 && cost(0, 2) + cost(2, 1) + cost(1, 0) < TourCost(cost, s.tour)) s.tour = {0, 2, 1};
    s.cost = TourCost(cost, s.tour);
    s.optimal = true;
    s.method = "trivial";
  } else if (n <= options.exact_max_nodes) {
    s = HeldKarp(cost, options.progress);
  } else {
    s = IteratedLocalSearch(cost, options, start);
  }
  s.seconds = SecondsSince(start);
  assert(static_cast<int>(s.tour.size()) == n);
  return s;
}

}  // namespace flue::plan

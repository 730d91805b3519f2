#include "planning/tsp.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"
#include "planning/tsplib.h"
#include "tests/support/flight_fixture.h"

namespace flue::plan {
namespace {

Eigen::MatrixXd Euclidean(const std::vector<Eigen::Vector2d>& points) {
  const auto n = static_cast<int>(points.size());
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d(i, j) = (points[i] - points[j]).norm();
  }
  return d;
}

double BruteForce(const Eigen::MatrixXd& d) {
  std::vector<int> rest(d.rows() - 1);
  std::iota(rest.begin(), rest.end(), 1);
  double best = 1e300;
  do {
    std::vector<int> tour = {0};
    tour.insert(tour.end(), rest.begin(), rest.end());
    best = std::min(best, TourCost(d, tour));
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

void ExpectPermutation(const std::vector<int>& tour, int n) {
  std::vector<int> sorted = tour;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> expected(n);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(sorted, expected);
  EXPECT_EQ(tour.front(), 0);
}

TEST(Tsp, HeldKarpEqualsBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coord(0, 100), cost(1, 50);
  for (int n = 4; n <= 9; ++n) {
    std::vector<Eigen::Vector2d> points;
    for (int i = 0; i < n; ++i) points.emplace_back(coord(rng), coord(rng));
    // Symmetric Euclidean and an asymmetric matrix (flight times up and down differ).
    Eigen::MatrixXd asymmetric(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) asymmetric(i, j) = i == j ? 0 : cost(rng);
    }
    for (const Eigen::MatrixXd& d : {Euclidean(points), asymmetric}) {
      const TspSummary s = SolveTsp(d);
      ExpectPermutation(s.tour, n);
      EXPECT_TRUE(s.optimal);
      EXPECT_NEAR(s.cost, BruteForce(d), 1e-9) << "n = " << n;
      EXPECT_NEAR(s.cost, TourCost(d, s.tour), 1e-9);
    }
  }
}

TEST(Tsp, HeuristicFindsTheHullOfPointsInConvexPosition) {
  // Points on an ellipse, shuffled: the optimal tour is the convex hull order.
  for (int n : {30, 100, 200}) {
    std::vector<Eigen::Vector2d> points;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n + 0.3 * std::sin(7.0 * i) / n;
      points.emplace_back(100 * std::cos(a), 60 * std::sin(a));
    }
    std::vector<Eigen::Vector2d> shuffled = points;
    std::shuffle(shuffled.begin() + 1, shuffled.end(), std::mt19937(n));
    double hull = 0;
    for (int i = 0; i < n; ++i) hull += (points[i] - points[(i + 1) % n]).norm();
    const TspSummary s = SolveTsp(Euclidean(shuffled));
    ExpectPermutation(s.tour, n);
    EXPECT_FALSE(s.optimal);
    EXPECT_LE(s.cost, hull * 1.02) << "n = " << n;
    EXPECT_GE(s.cost, hull - 1e-9);
  }
}

struct Published {
  const char* file;
  double optimum;
};

TEST(Tsp, TsplibInstancesAgainstPublishedOptima) {
  for (const Published& p : {Published{"ulysses16.tsp", 6859}, Published{"gr17.tsp", 2085},
                             Published{"berlin52.tsp", 7542}}) {
    const TsplibProblem problem = ReadTsplib(std::string(FLUE_TSP_DATA) + "/" + p.file);
    const TspSummary s = SolveTsp(problem.distances);
    ExpectPermutation(s.tour, static_cast<int>(problem.distances.rows()));
    EXPECT_LE(s.cost, p.optimum * 1.02) << p.file;
    EXPECT_GE(s.cost, p.optimum) << p.file;
    std::printf("%s: %s tour %.0f, published optimum %.0f (%.2f %%), %.3f s\n", p.file,
                s.method.c_str(), s.cost, p.optimum, 100 * (s.cost / p.optimum - 1), s.seconds);
  }
  // ulysses16 is solved exactly; gr17 too when Held-Karp is allowed 17 nodes.
  EXPECT_EQ(SolveTsp(ReadTsplib(std::string(FLUE_TSP_DATA) + "/ulysses16.tsp").distances).cost,
            6859);
  TspOptions exact;
  exact.exact_max_nodes = 17;
  EXPECT_EQ(SolveTsp(ReadTsplib(std::string(FLUE_TSP_DATA) + "/gr17.tsp").distances, exact).cost,
            2085);
}

TEST(Tsp, SameSeedSameTour) {
  const TsplibProblem p = ReadTsplib(std::string(FLUE_TSP_DATA) + "/berlin52.tsp");
  EXPECT_EQ(SolveTsp(p.distances).tour, SolveTsp(p.distances).tour);
}

TEST(Tsp, BadInputIsRefused) {
  EXPECT_THROW(SolveTsp(Eigen::MatrixXd::Zero(3, 4)), InputError);
  Eigen::MatrixXd d = Eigen::MatrixXd::Ones(5, 5);
  d(1, 2) = -1;
  EXPECT_THROW(SolveTsp(d), InputError);
  TspOptions options;
  options.restarts = 0;
  EXPECT_THROW(SolveTsp(Eigen::MatrixXd::Ones(5, 5), options), InputError);
  EXPECT_EQ(SolveTsp(Eigen::MatrixXd::Zero(1, 1)).tour, std::vector<int>{0});
}

TEST(Tsplib, MalformedFilesNameTheLine) {
  io::testing::TempDir dir;
  const std::string header = "NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n";
  auto error_of = [&](const std::string& body) {
    io::testing::WriteFile(dir / "x.tsp", body);
    try {
      ReadTsplib(dir / "x.tsp");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(header + "NODE_COORD_SECTION\n1 0 0\n2 1 x\n3 2 2\nEOF\n")
                .find("x.tsp:7: expected 'node x y'"),
            std::string::npos);
  EXPECT_NE(error_of(header + "NODE_COORD_SECTION\n1 0 0\n2 1 1\n")
                .find("NODE_COORD_SECTION ends after 2 of 3"),
            std::string::npos);
  EXPECT_NE(
      error_of(header + "NODE_COORD_SECTION\n1 0 0\n1 1 1\n3 2 2\n").find("x.tsp:7: node number 1"),
      std::string::npos);
  EXPECT_NE(error_of("NAME: x\nTYPE: ATSP\n").find("x.tsp:2: TYPE 'ATSP' is not supported"),
            std::string::npos);
  EXPECT_NE(error_of("NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: XRAY1\n")
                .find("EDGE_WEIGHT_TYPE 'XRAY1'"),
            std::string::npos);
  EXPECT_NE(error_of(header + "NODE_COORD_SECTION\n1 0 0\n2 1 1\n3 2 2\nBLUE_SECTION\nEOF\n")
                .find("x.tsp:9: unknown keyword 'BLUE_SECTION'"),
            std::string::npos);
  EXPECT_NE(
      error_of("NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: "
               "UPPER_ROW\nEDGE_WEIGHT_SECTION\n1 2\nEOF\n")
          .find("too few numbers"),
      std::string::npos);
}

// Every section TSPLIB 95 defines is read or skipped; ATT and 3-D distances
// as the format defines them.
TEST(Tsplib, SkipsTheSectionsATourDoesNotNeed) {
  io::testing::TempDir dir;
  io::testing::WriteFile(
      dir / "x.tsp",
      "NAME: x\nTYPE: TSP\nCOMMENT: one\nCOMMENT: two\nDIMENSION: 4\nCAPACITY: 10\n"
      "EDGE_WEIGHT_TYPE: EUC_3D\nNODE_COORD_TYPE: THREED_COORDS\nDISPLAY_DATA_TYPE: "
      "COORD_DISPLAY\nNODE_COORD_SECTION\n1 0 0 0\n2 3 4 0\n3 3 4 12\n4 0 0 12\n"
      "DEPOT_SECTION\n1\n-1\nDEMAND_SECTION\n1 0\n2 1\n3 1\n4 1\nFIXED_EDGES_SECTION\n1 2\n-1\n"
      "DISPLAY_DATA_SECTION\n1 0 0\n2 1 1\n3 2 2\n4 3 3\nTOUR_SECTION\n1 2 3 4 -1\n-1\n"
      "EDGE_DATA_SECTION\n1 2\n-1\nEOF\n");
  const TsplibProblem p = ReadTsplib(dir / "x.tsp");
  EXPECT_EQ(p.distances(0, 1), 5);
  EXPECT_EQ(p.distances(0, 2), 13);
  EXPECT_EQ(p.distances(1, 3), 13);
  io::testing::WriteFile(dir / "a.tsp",
                         "NAME: a\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: ATT\n"
                         "NODE_COORD_SECTION\n1 0 0\n2 30 40\nEOF\n");
  EXPECT_EQ(ReadTsplib(dir / "a.tsp").distances(0, 1), 16);  // sqrt(2500 / 10) = 15.8 -> 16
  io::testing::WriteFile(dir / "c.tsp",
                         "NAME: c\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                         "EDGE_WEIGHT_FORMAT: UPPER_COL\nEDGE_WEIGHT_SECTION\n1\n2 3\nEOF\n");
  const Eigen::MatrixXd c = ReadTsplib(dir / "c.tsp").distances;  // column-wise: (0,1) (0,2) (1,2)
  EXPECT_EQ(c(0, 1), 1);
  EXPECT_EQ(c(0, 2), 2);
  EXPECT_EQ(c(1, 2), 3);
}

TEST(Tsp, TourLengthsThatOverflowAreRefused) {
  EXPECT_THROW(SolveTsp(Eigen::MatrixXd::Constant(4, 4, 1e308)), InputError);
  TspOptions options;
  options.time_limit_s = 0;
  EXPECT_THROW(SolveTsp(Eigen::MatrixXd::Ones(5, 5), options), InputError);
}

TEST(Tsplib, TourFileRoundTrip) {
  io::testing::TempDir dir;
  WriteTsplibTour(dir / "t.tour", "t", {0, 2, 1}, 12.5);
  EXPECT_EQ(io::testing::ReadFile(dir / "t.tour"),
            "NAME : t.tour\nTYPE : TOUR\nCOMMENT : length 12.5 (flue)\nDIMENSION : "
            "3\nTOUR_SECTION\n1\n3\n2\n-1\nEOF\n");
}

}  // namespace
}  // namespace flue::plan

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "sightline/core/error.hpp"
#include "sightline/core/geometry.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"

using namespace sightline;

TEST(Units, ParsesLengthsAnglesDurations) {
  EXPECT_DOUBLE_EQ(parse_length("1mm"), 1e-3);
  EXPECT_DOUBLE_EQ(parse_length("200 mm"), 0.2);
  EXPECT_DOUBLE_EQ(parse_length("0.5m"), 0.5);
  EXPECT_DOUBLE_EQ(parse_length("3"), 3e-3);
  EXPECT_DOUBLE_EQ(parse_length("3", LengthUnit::kMetre), 3.0);
  EXPECT_NEAR(parse_angle("70deg"), 70.0 * M_PI / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(parse_angle("1.5rad"), 1.5);
  EXPECT_DOUBLE_EQ(parse_duration("500ms"), 0.5);
  EXPECT_THROW(parse_length("abc"), Error);
  EXPECT_THROW(parse_length("1furlong"), Error);
  EXPECT_THROW(parse_angle("nan"), Error);
}

TEST(Pose, ComposeInverseAndLookAlong) {
  const Pose a(Vec3(1, 2, 3), Quat(Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized())));
  const Pose b(Vec3(-1, 0.5, 2), Quat(Eigen::AngleAxisd(-1.1, Vec3(0, 0, 1))));
  const Vec3 p(0.2, -0.7, 1.3);
  EXPECT_LT(((a * b).apply(p) - a.apply(b.apply(p))).norm(), 1e-12);
  EXPECT_LT(((a * a.inverse()).position).norm(), 1e-12);
  for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 0, 0), Vec3(0.3, -0.4, 0.5)}) {
    const Pose v = pose_looking_along(Vec3(1, 1, 1), axis, 0.4);
    EXPECT_LT((v.z_axis() - axis.normalized()).norm(), 1e-12);
    EXPECT_NEAR(v.rotation().determinant(), 1.0, 1e-12);
  }
}

TEST(Random, StreamsAreIndependentOfOrder) {
  Rng a(derive_seed(7, 3)), b(derive_seed(7, 3)), c(derive_seed(7, 4));
  EXPECT_EQ(a(), b());
  EXPECT_NE(Rng(derive_seed(7, 3))(), c());
  Rng r(1);
  for (int i = 0; i < 1000; ++i) {
    const double u = uniform01(r);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_LT(uniform_index(r, 7), 7u);
  }
}

TEST(Parallel, CoversEveryIndexOnce) {
  std::vector<int> hits(10007, 0);
  parallel_for(hits.size(), 2, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) hits[i] += 1;
  });
  for (int h : hits) ASSERT_EQ(h, 1);
}

TEST(Parallel, HelpersRunEveryTaskOnceBesideMain) {
  for (int threads : {1, 2, 4}) {
    SCOPED_TRACE(threads);
    std::vector<int> done(200, 0);
    run_with_helpers(threads, [&](const Spawn& spawn) {
      for (std::size_t i = 0; i < done.size(); ++i) {
        spawn([&done, i] { done[i] += 1; });
        // main may run parallel loops of its own meanwhile (isolated from the tasks)
        std::atomic<std::size_t> covered{0};
        parallel_for(64, threads, [&](std::size_t b, std::size_t e) { covered += e - b; });
        ASSERT_EQ(covered.load(), 64u);
      }
    });
    for (int d : done) ASSERT_EQ(d, 1);
  }
  // One thread: the tasks run after main, in the order spawned.
  std::vector<int> order;
  bool main_returned = false;
  run_with_helpers(1, [&](const Spawn& spawn) {
    for (int i = 0; i < 5; ++i)
      spawn([&order, &main_returned, i] {
        EXPECT_TRUE(main_returned);
        order.push_back(i);
      });
    main_returned = true;
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(Parallel, HelpersRethrowTheFirstErrorAfterTheTasks) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    std::atomic<int> finished{0};
    const auto slow = [&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ++finished;
    };
    EXPECT_THROW(run_with_helpers(threads,
                                  [&](const Spawn& spawn) {
                                    for (int i = 0; i < 4; ++i) spawn(slow);
                                    spawn([] { throw Error("task failed"); });
                                  }),
                 Error);
    EXPECT_THROW(run_with_helpers(threads,
                                  [&](const Spawn& spawn) {
                                    spawn(slow);
                                    throw Error("main failed");
                                  }),
                 Error);
    // Every task that ran did so before its call returned: none touches `finished` later.
    const int seen = finished.load();
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    EXPECT_EQ(finished.load(), seen);
    EXPECT_LE(seen, 5);
  }
}

TEST(AtomicFile, FailureLeavesNoFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "sightline_atomic_test";
  fs::create_directories(dir);
  const fs::path target = dir / "out.txt";
  fs::remove(target);
  EXPECT_THROW(io::write_file_atomically(target,
                                         [](std::ostream& o) {
                                           o << "partial";
                                           throw Error("boom");
                                         }),
               Error);
  EXPECT_FALSE(fs::exists(target));
  for (auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
  io::write_text_atomically(target, "done");
  std::ifstream in(target);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "done");
  EXPECT_THROW(io::write_text_atomically(dir / "missing" / "x.txt", "x"), Error);
}

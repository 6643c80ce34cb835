// The communicator's collectives, on however many ranks the test was launched with.
#include <gtest/gtest.h>

#include "approx/comm/communicator.h"

namespace de {
namespace {

const Communicator& world() { return Communicator::world(); }

TEST(Communicator, ExchangeDeliversEachRanksMessageToItsAddressee) {
  const int me = world().rank(), n = world().size();
  std::vector<Bytes> out(static_cast<std::size_t>(n));
  // Rank r sends rank q (q + 1) values r·100 + q; none to itself when there are others.
  for (int q = 0; q < n; ++q)
    if (q != me || n == 1) out[std::size_t(q)] = bytes_of(std::vector<int>(std::size_t(q + 1), me * 100 + q));
  const std::vector<Bytes> in = world().exchange(out);
  ASSERT_EQ(int(in.size()), n);
  for (int r = 0; r < n; ++r) {
    const auto got = values_of<int>(in[std::size_t(r)]);
    if (r == me && n > 1) {
      EXPECT_TRUE(got.empty());
      continue;
    }
    EXPECT_EQ(got, std::vector<int>(std::size_t(me + 1), r * 100 + me)) << "from rank " << r;
  }
}

TEST(Communicator, AllGatherIsInRankOrderOnEveryRank) {
  const int me = world().rank(), n = world().size();
  const auto all = world().all_gather(bytes_of(std::vector<double>(std::size_t(me), 0.5 * me)));
  ASSERT_EQ(int(all.size()), n);
  for (int r = 0; r < n; ++r) EXPECT_EQ(values_of<double>(all[std::size_t(r)]), std::vector<double>(std::size_t(r), 0.5 * r));
}

TEST(Communicator, TokenPassesThroughTheRanksInOrder) {
  const int me = world().rank(), n = world().size();
  std::vector<int> token;
  if (me > 0) token = values_of<int>(world().receive(me - 1));
  token.push_back(me);
  if (me + 1 < n) world().send(me + 1, bytes_of(token));
  const auto last = values_of<int>(world().broadcast(bytes_of(token), n - 1));
  std::vector<int> expected(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) expected[std::size_t(r)] = r;
  EXPECT_EQ(last, expected);
}

TEST(Communicator, SumAndMaxOverRanks) {
  const int n = world().size();
  EXPECT_EQ(world().sum(std::uint64_t(world().rank()) + 1), std::uint64_t(n) * (n + 1) / 2);
  EXPECT_EQ(world().max(double(world().rank())), double(n - 1));
}

TEST(Communicator, SumsAndSumsBeforeAreElementByElement) {
  const std::uint64_t me = std::uint64_t(world().rank()), n = std::uint64_t(world().size());
  const std::vector<std::uint64_t> mine{me + 1, 2 * me, 7};
  EXPECT_EQ(world().sums(mine), (std::vector<std::uint64_t>{n * (n + 1) / 2, n * (n - 1), 7 * n}));
  EXPECT_EQ(world().sums_before(mine), (std::vector<std::uint64_t>{me * (me + 1) / 2, me * (me - 1), 7 * me}));
}

TEST(Communicator, AgreeThrowsOnEveryRankWithTheFirstFailedRanksMessage) {
  const int n = world().size();
  // The last rank and (with three or more) rank 1 fail; every rank hears rank 1's (or the only) message.
  const int first = n >= 3 ? 1 : n - 1;
  const bool fails = world().rank() == n - 1 || (n >= 3 && world().rank() == 1);
  std::string what;
  try {
    world().agree(fails ? "bad block on rank " + std::to_string(world().rank()) : "");
  } catch (const RankError& e) {
    what = e.what();
  }
  const std::string expected =
      n == 1 ? "bad block on rank 0" : "rank " + std::to_string(first) + ": bad block on rank " + std::to_string(first);
  EXPECT_EQ(what, expected);
  EXPECT_NO_THROW(world().agree(""));
}

TEST(Communicator, SelfIsOneRankWhateverTheLaunch) {
  EXPECT_EQ(Communicator::self().size(), 1);
  EXPECT_EQ(Communicator::self().rank(), 0);
  const auto back = Communicator::self().exchange({bytes_of(std::vector<int>{1, 2, 3})});
  EXPECT_EQ(values_of<int>(back[0]), (std::vector<int>{1, 2, 3}));
}

}  // namespace
}  // namespace de

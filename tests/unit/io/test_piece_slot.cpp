// Pieces write their counted values in place; a gap or values beyond a piece's part are joined by one copy.
#include <gtest/gtest.h>

#include <vector>

#include "io/detail/piece_slot.hpp"

namespace meshlod::test {
namespace {

using io_detail::PieceSlot;

std::vector<PieceSlot<int>> slots_over(std::vector<int>& array, const std::vector<std::size_t>& parts) {
  std::vector<PieceSlot<int>> slots;
  std::size_t begin = 0;
  for (std::size_t n : parts) {
    slots.emplace_back(array.data() + begin, n);
    begin += n;
  }
  return slots;
}

TEST(PieceSlot, ExactPartsStayWhereTheyWereWritten) {
  std::vector<int> array(5);
  const int* storage = array.data();
  auto slots = slots_over(array, {2, 0, 3});
  slots[0].push_back(1);
  slots[0].push_back(2);
  for (int v : {3, 4, 5}) slots[2].push_back(v);
  EXPECT_TRUE(slots[0].exact() && slots[1].exact() && slots[2].exact());
  io_detail::join_slots(array, std::span<PieceSlot<int>>(slots));
  EXPECT_EQ(array.data(), storage);  // no copy
  EXPECT_EQ(array, (std::vector<int>{1, 2, 3, 4, 5}));
}

TEST(PieceSlot, GapsAndOverflowsAreJoinedInOrder) {
  std::vector<int> array(6);
  auto slots = slots_over(array, {2, 2, 2});
  slots[0].push_back(1);  // one short
  for (int v : {2, 3, 4, 5}) slots[1].push_back(v);  // two beyond its part
  for (int v : {6, 7, 8}) slots[2].push_back(v);
  slots[2].truncate(1);  // back into its part: drops 7 and 8
  EXPECT_EQ(slots[1].size(), 4u);
  EXPECT_FALSE(slots[0].exact());
  io_detail::join_slots(array, std::span<PieceSlot<int>>(slots));
  EXPECT_EQ(array, (std::vector<int>{1, 2, 3, 4, 5, 6}));
}

TEST(PieceSlot, TruncateInsideTheOverflow) {
  std::vector<int> array(1);
  auto slots = slots_over(array, {1});
  for (int v : {1, 2, 3, 4}) slots[0].push_back(v);
  slots[0].truncate(2);
  EXPECT_EQ(slots[0].size(), 2u);
  io_detail::join_slots(array, std::span<PieceSlot<int>>(slots));
  EXPECT_EQ(array, (std::vector<int>{1, 2}));
}

TEST(PieceSlot, OneSlotWithoutAPartGivesItsOwnVector) {
  std::vector<int> array;
  std::vector<PieceSlot<int>> slots(1);
  slots[0].extra().reserve(8);
  const int* storage = slots[0].extra().data();
  for (int v : {1, 2, 3}) slots[0].push_back(v);
  io_detail::join_slots(array, std::span<PieceSlot<int>>(slots));
  EXPECT_EQ(array.data(), storage);  // moved, not copied
  EXPECT_EQ(array, (std::vector<int>{1, 2, 3}));
}

}  // namespace
}  // namespace meshlod::test

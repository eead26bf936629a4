// core/bytes.h: what a work item sends between ranks comes back bit for bit, in order, and bytes
// cut short or counts larger than what is left are refused rather than read past the end.

#include "mmt/core/bytes.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <limits>

namespace mmt {
namespace {

TEST(Bytes, ValuesVectorsTextAndNamedNumbersComeBackBitForBit) {
  ByteWriter w;
  const double awkward = std::nextafter(0.1, 1.0);  // not the double 0.1 prints as
  w.Put(awkward);
  w.Put(-std::numeric_limits<double>::denorm_min());
  w.Put(std::numeric_limits<double>::quiet_NaN());
  w.Put(42);
  w.Put(true);
  const Eigen::Matrix3d m = (Eigen::Matrix3d() << 1, 2, 3, 4, 5, 6, 7, 8, 1e-300).finished();
  w.Put(m);
  w.PutVector(std::vector<Eigen::Vector3f>{{1.5f, -2.0f, 3.25f}, {0, 0, 1e-30f}});
  w.PutVector(std::vector<uint8_t>{});
  w.PutString(std::string("a\0b", 3));
  w.PutNamed({{"rot_err_deg", 0.0711}, {"", -0.0}});

  ByteReader r(w.bytes());
  const double a = r.Get<double>();
  EXPECT_EQ(std::memcmp(&a, &awkward, sizeof a), 0);
  EXPECT_EQ(r.Get<double>(), -std::numeric_limits<double>::denorm_min());
  EXPECT_TRUE(std::isnan(r.Get<double>()));
  EXPECT_EQ(r.Get<int>(), 42);
  EXPECT_TRUE(r.Get<bool>());
  EXPECT_EQ(r.Get<Eigen::Matrix3d>(), m);
  const auto v = r.GetVector<Eigen::Vector3f>();
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], Eigen::Vector3f(1.5f, -2.0f, 3.25f));
  EXPECT_EQ(v[1].z(), 1e-30f);
  EXPECT_TRUE(r.GetVector<uint8_t>().empty());
  EXPECT_EQ(r.GetString(), std::string("a\0b", 3));
  const auto named = r.GetNamed();
  ASSERT_EQ(named.size(), 2u);
  EXPECT_EQ(named[0].first, "rot_err_deg");
  EXPECT_EQ(named[0].second, 0.0711);
  EXPECT_TRUE(std::signbit(named[1].second));
  EXPECT_TRUE(r.AtEnd());
}

TEST(Bytes, CutShortOrOverlongCountsAreRefused) {
  ByteWriter w;
  w.PutVector(std::vector<double>{1, 2, 3});
  const std::string bytes = w.bytes();
  ByteReader cut(std::string_view(bytes).substr(0, bytes.size() - 1));
  EXPECT_THROW(cut.GetVector<double>(), std::runtime_error);
  ByteWriter lie;
  lie.Put<uint64_t>(uint64_t{1} << 60);  // a count no bytes follow
  ByteReader r(lie.bytes());
  EXPECT_THROW(r.GetString(), std::runtime_error);
  ByteReader r2(lie.bytes());
  EXPECT_THROW(r2.GetCount(8), std::runtime_error);
  ByteReader empty("");
  EXPECT_THROW(empty.Get<int>(), std::runtime_error);
}

}  // namespace
}  // namespace mmt

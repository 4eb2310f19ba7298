// The contact detector: a Schmitt trigger per foot on the measured normal force.
#include <gtest/gtest.h>

#include <limits>

#include "estimation/contact_detector.hpp"
#include "io/config.hpp"

namespace telewalk::estimation {
namespace {

TEST(ContactDetector, HysteresisKeepsNoiseNearAThresholdFromChattering) {
  ContactDetectorOptions o;  // on above 15 %, off below 5 % of the weight
  ContactDetector d(o, 300.0);
  EXPECT_DOUBLE_EQ(d.onThresholdN(), 45.0);
  EXPECT_DOUBLE_EQ(d.offThresholdN(), 15.0);
  d.reset(true, true);
  // The right foot unloads through the band: contact lost only below 15 N.
  for (double fz : {200.0, 80.0, 40.0, 20.0, 16.0}) {
    d.update(150, fz);
    EXPECT_TRUE(d.inContact(1)) << fz;
  }
  d.update(150, 14.0);
  EXPECT_FALSE(d.inContact(1));
  EXPECT_EQ(d.switches(), 1);
  // Noise of +-10 N around 30 N (inside the band) changes nothing.
  for (int k = 0; k < 100; ++k) d.update(300, 30.0 + ((k % 2) ? 10.0 : -10.0));
  EXPECT_FALSE(d.inContact(1));
  EXPECT_EQ(d.switches(), 1);
  d.update(150, 46.0);  // touchdown
  EXPECT_TRUE(d.inContact(1));
  EXPECT_EQ(d.switches(), 2);
  EXPECT_TRUE(d.inContact(0));
}

TEST(ContactDetector, NonFiniteForcesChangeNothing) {
  ContactDetector d({}, 300.0);
  d.reset(true, false);
  d.update(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(d.inContact(0));
  EXPECT_FALSE(d.inContact(1));
  EXPECT_EQ(d.switches(), 0);
}

TEST(ContactDetector, ConfigIsValidated) {
  const auto good = io::ConfigFile::parse("on_weight_ratio = 0.2\noff_weight_ratio = 0.1\n", "c.toml");
  const ContactDetectorOptions o = ContactDetectorOptions::fromConfig(good.root());
  EXPECT_DOUBLE_EQ(o.on_weight_ratio, 0.2);
  for (const auto& [text, key] : {std::pair{"on_weight_ratio = 0.1\noff_weight_ratio = 0.2\n", "off_weight_ratio"},
                                  std::pair{"on_weight_ratio = -0.1\n", "on_weight_ratio"},
                                  std::pair{"on = 0.1\n", "on"}}) {
    const auto f = io::ConfigFile::parse(text, "c.toml");
    try {
      ContactDetectorOptions::fromConfig(f.root());
      ADD_FAILURE() << text;
    } catch (const io::ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_GT(e.line(), 0);
    }
  }
}

}  // namespace
}  // namespace telewalk::estimation

#include "estimation/contact_detector.hpp"

#include <cmath>

#include "io/config.hpp"

namespace telewalk::estimation {

ContactDetectorOptions ContactDetectorOptions::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"on_weight_ratio", "off_weight_ratio"});
  ContactDetectorOptions o;
  o.on_weight_ratio = t.getDouble("on_weight_ratio", o.on_weight_ratio, io::Range{0.0, 1.0, true, false});
  o.off_weight_ratio = t.getDouble("off_weight_ratio", o.off_weight_ratio, io::Range{0.0, 1.0, true, false});
  if (!(o.off_weight_ratio < o.on_weight_ratio))
    t.fail("off_weight_ratio", "must be below on_weight_ratio (the hysteresis band)");
  return o;
}

ContactDetector::ContactDetector(const ContactDetectorOptions& o, double weight_n)
    : on_n_(o.on_weight_ratio * weight_n), off_n_(o.off_weight_ratio * weight_n) {}

void ContactDetector::reset(bool left, bool right) {
  contact_ = {left, right};
  switches_ = 0;
}

void ContactDetector::update(double fz_left, double fz_right) {
  const double fz[2] = {fz_left, fz_right};
  for (std::size_t f = 0; f < 2; ++f) {
    if (!std::isfinite(fz[f])) continue;
    const bool next = contact_[f] ? !(fz[f] < off_n_) : fz[f] > on_n_;
    if (next != contact_[f]) ++switches_;
    contact_[f] = next;
  }
}

}  // namespace telewalk::estimation

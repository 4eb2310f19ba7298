#include "control/zmp_com_controller.hpp"

#include "io/config.hpp"

#include <fmt/format.h>

#include <string>

namespace telewalk::control {

std::string ZmpComController::Options::check(double omega) const {
  for (int i = 0; i < 2; ++i) {
    if (!(k_zmp[i] > 0.0 && k_zmp[i] < omega))
      return fmt::format("k_zmp: k_zmp[{}] = {} breaks 0 < Kzmp < omega I (omega = {:.4f})", i, k_zmp[i], omega);
    if (!(k_com[i] > omega))
      return fmt::format("k_com: k_com[{}] = {} breaks Kcom > omega I (omega = {:.4f})", i, k_com[i], omega);
    // 1 / the shortest control period accepted: a larger gain overshoots at every rate (1e308 crashed).
    if (!(k_com[i] <= 1e4)) return fmt::format("k_com: k_com[{}] = {}: expected at most 1e4", i, k_com[i]);
  }
  return {};
}

ZmpComController::Options ZmpComController::Options::fromConfig(const io::ConfigTable& t, double omega) {
  t.rejectUnknownKeys({"k_zmp", "k_com", "measured_zmp_cutoff_hz"});
  Options o;
  if (t.has("k_zmp")) {
    const auto v = t.getDoubleArray("k_zmp", 2);
    o.k_zmp = {v[0], v[1]};
  }
  if (t.has("k_com")) {
    const auto v = t.getDoubleArray("k_com", 2);
    o.k_com = {v[0], v[1]};
  }
  o.measured_zmp_cutoff_hz = t.getDouble("measured_zmp_cutoff_hz", o.measured_zmp_cutoff_hz, io::Range::nonNegative());
  if (const std::string err = o.check(omega); !err.empty()) {
    const auto colon = err.find(':');
    t.fail(err.substr(0, colon), err.substr(colon + 2));
  }
  return o;
}

}  // namespace telewalk::control

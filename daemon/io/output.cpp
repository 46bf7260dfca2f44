// SPDX-License-Identifier: MIT
#include "output.hpp"

#include <cmath>

#include "toml_reader.hpp"

namespace att::io {

double deliver_samples(SnapshotRing& ring, const Outputs& outputs, double last_t_s) {
  AttitudeSnapshot snap;
  bool any = false;
  while (ring.pop(&snap)) {
    for (const auto& out : outputs) out->on_sample(snap);
    last_t_s = snap.t_s;
    any = true;
  }
  if (any) {
    for (const auto& out : outputs) out->end_of_samples();
  }
  return last_t_s;
}

double earliest_output_due_s(const Outputs& outputs) {
  double due_s = HUGE_VAL;
  for (const auto& out : outputs) due_s = std::fmin(due_s, out->next_output_due_s());
  return due_s;
}

double samples_until_due(double due_s, double last_sample_t_s, double period_s,
                         double max_samples) {
  if (!(due_s < HUGE_VAL)) return max_samples;
  const double n = std::ceil((due_s - last_sample_t_s) / period_s - 0.75);
  return std::fmin(std::fmax(n, 1.0), max_samples);
}

void read_interface(TomlSection& s, std::string* interface) {
  if (s.get_string("interface", interface) &&
      (interface->empty() || interface->size() >= 16 || interface->find('/') != std::string::npos))
    s.error(s.node("interface"), "interface", "must be a network interface name (1-15 chars)");
}

}  // namespace att::io

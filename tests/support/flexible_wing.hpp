#pragma once
// Seed 001's wing strip at the smallest grid the flow accepts (8 cells per chord, a 10 x 8
// chord box), shared by the fsi and flight tests of the 2D flexible wing.
#include "fsi/flexible_wing_flow.hpp"

namespace wbtest {

inline wb::FlexibleWingSetup tiny_flexible_wing() {
  wb::FlexibleWingSetup s; // seed 001 §2.3 morphology, f / f1 = 0.414
  s.cells_per_chord = 8;
  s.domain_width_chords = 10;
  s.domain_height_chords = 8;
  s.sponge_chords = 1;
  s.elements = 8;
  return s;
}

} // namespace wbtest

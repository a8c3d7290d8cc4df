#pragma once
// Saved flow fields: a compact binary file in the host's byte order (little-endian on x86-64,
// the only target so far) with a 96-byte header, read back by
// read_fields() (and by the plots of report/). Layout (docs/CFD.md "Field files"):
//   bytes  0..7   magic "WBFIELD1"
//   8..11  uint32 dim (2 or 3)      12..15 uint32 number of fields F
//   16..27 int32 n[3] cells per direction (n[2] = 1 in 2D)
//   28..31 uint32 0 (reserved)
//   32..39 float64 h [m]            40..63 float64 origin[3] [m]
//   64..71 float64 time [s]         72..95 reserved (zero)
//   then F names of 16 bytes (NUL padded, with the unit after a space: "vorticity 1/s"),
//   then F blocks of n0 n1 n2 float32 values, dimension 0 fastest.
// Values are cell-centred, except 2D vorticity, which is at the cells' upper-right corners.
#include "core/types.hpp"

#include <array>
#include <string>
#include <vector>

namespace wb::cfd {

struct FieldFile {
  int dim = 2;
  std::array<int, 3> n{1, 1, 1};
  Real h_m = 0;
  std::array<Real, 3> origin_m{0, 0, 0};
  Real time_s = 0;
  std::vector<std::string> names;         // at most 15 characters each
  std::vector<std::vector<float>> values; // one block per name
};

// the file's bytes; throws SimError(kInvalidInput) for a malformed set (names and blocks
// differ, a name of 16 characters or more, a block of the wrong size)
std::string encode_fields(const FieldFile &f);
// from the bytes; throws SimError(kIo) for short or foreign data (`what` names it)
FieldFile decode_fields(const std::string &bytes, const std::string &what = "field data");
// throws SimError(kIo) when the file cannot be written, kInvalidInput for a malformed set
void write_fields(const std::string &path, const FieldFile &f);
// throws SimError(kIo) for a missing, short or foreign file
FieldFile read_fields(const std::string &path);

} // namespace wb::cfd

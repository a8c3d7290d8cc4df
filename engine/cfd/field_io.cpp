#include "cfd/field_io.hpp"

#include "core/error.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

namespace wb::cfd {

namespace {
constexpr char kMagic[8] = {'W', 'B', 'F', 'I', 'E', 'L', 'D', '1'};
constexpr std::size_t kHeader = 96, kName = 16;

struct File {
  std::FILE *f;
  ~File() {
    if (f)
      std::fclose(f);
  }
};

template <class T> void put(unsigned char *buf, std::size_t at, T v) {
  std::memcpy(buf + at, &v, sizeof(T));
}
template <class T> T get(const unsigned char *buf, std::size_t at) {
  T v;
  std::memcpy(&v, buf + at, sizeof(T));
  return v;
}
} // namespace

std::string encode_fields(const FieldFile &f) {
  const std::size_t count = static_cast<std::size_t>(f.n[0]) * static_cast<std::size_t>(f.n[1]) *
                            static_cast<std::size_t>(f.n[2]);
  if (f.names.size() != f.values.size())
    throw SimError(ErrorKind::kInvalidInput, "", "field file: names and value blocks differ");
  for (std::size_t k = 0; k < f.names.size(); ++k) {
    if (f.names[k].size() >= kName)
      throw SimError(ErrorKind::kInvalidInput, "",
                     "field file: name '" + f.names[k] + "' is longer than 15 characters");
    if (f.values[k].size() != count)
      throw SimError(ErrorKind::kInvalidInput, "",
                     "field file: block '" + f.names[k] + "' has " +
                         std::to_string(f.values[k].size()) + " values, the grid " +
                         std::to_string(count));
  }
  std::string out(kHeader + kName * f.names.size() + sizeof(float) * count * f.values.size(), '\0');
  auto *head = reinterpret_cast<unsigned char *>(out.data());
  std::memcpy(head, kMagic, 8);
  put<std::uint32_t>(head, 8, static_cast<std::uint32_t>(f.dim));
  put<std::uint32_t>(head, 12, static_cast<std::uint32_t>(f.names.size()));
  for (int d = 0; d < 3; ++d)
    put<std::int32_t>(head, 16 + 4 * static_cast<std::size_t>(d), f.n[static_cast<std::size_t>(d)]);
  put<double>(head, 32, f.h_m);
  for (int d = 0; d < 3; ++d)
    put<double>(head, 40 + 8 * static_cast<std::size_t>(d),
                f.origin_m[static_cast<std::size_t>(d)]);
  put<double>(head, 64, f.time_s);
  std::size_t at = kHeader;
  for (const auto &name : f.names) {
    std::memcpy(head + at, name.data(), name.size());
    at += kName;
  }
  for (const auto &block : f.values) {
    std::memcpy(head + at, block.data(), block.size() * sizeof(float));
    at += block.size() * sizeof(float);
  }
  return out;
}

FieldFile decode_fields(const std::string &bytes, const std::string &what) {
  const auto *head = reinterpret_cast<const unsigned char *>(bytes.data());
  if (bytes.size() < kHeader || std::memcmp(head, kMagic, 8) != 0)
    throw SimError(ErrorKind::kIo, "", what + " is not a wingbeat field file (no WBFIELD1 header)");
  FieldFile f;
  f.dim = static_cast<int>(get<std::uint32_t>(head, 8));
  const auto nf = get<std::uint32_t>(head, 12);
  for (int d = 0; d < 3; ++d)
    f.n[static_cast<std::size_t>(d)] =
        get<std::int32_t>(head, 16 + 4 * static_cast<std::size_t>(d));
  f.h_m = get<double>(head, 32);
  for (int d = 0; d < 3; ++d)
    f.origin_m[static_cast<std::size_t>(d)] =
        get<double>(head, 40 + 8 * static_cast<std::size_t>(d));
  f.time_s = get<double>(head, 64);
  if ((f.dim != 2 && f.dim != 3) || nf > 64 || f.n[0] < 1 || f.n[1] < 1 || f.n[2] < 1 ||
      static_cast<double>(f.n[0]) * f.n[1] * f.n[2] > 4e9)
    throw SimError(ErrorKind::kIo, "", what + ": implausible field file header");
  const std::size_t count = static_cast<std::size_t>(f.n[0]) * static_cast<std::size_t>(f.n[1]) *
                            static_cast<std::size_t>(f.n[2]);
  std::size_t at = kHeader;
  for (std::uint32_t k = 0; k < nf; ++k) {
    if (bytes.size() < at + kName)
      throw SimError(ErrorKind::kIo, "", what + ": truncated field names");
    char buf[kName + 1] = {};
    std::memcpy(buf, head + at, kName);
    f.names.emplace_back(buf);
    at += kName;
  }
  for (std::uint32_t k = 0; k < nf; ++k) {
    if (bytes.size() < at + count * sizeof(float))
      throw SimError(ErrorKind::kIo, "", what + ": truncated field '" + f.names[k] + "'");
    std::vector<float> block(count);
    std::memcpy(block.data(), head + at, count * sizeof(float));
    at += count * sizeof(float);
    f.values.push_back(std::move(block));
  }
  return f;
}

void write_fields(const std::string &path, const FieldFile &f) {
  const std::string bytes = encode_fields(f);
  File out{std::fopen(path.c_str(), "wb")};
  if (!out.f)
    throw SimError(ErrorKind::kIo, "", "cannot write field file " + path);
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), out.f) == bytes.size();
  ok = std::fclose(out.f) == 0 && ok;
  out.f = nullptr;
  if (!ok)
    throw SimError(ErrorKind::kIo, "", "writing field file " + path + " failed (disk full?)");
}

FieldFile read_fields(const std::string &path) {
  File in{std::fopen(path.c_str(), "rb")};
  if (!in.f)
    throw SimError(ErrorKind::kIo, "", "cannot read field file " + path);
  std::string bytes;
  char buf[1 << 16];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, in.f)) > 0)
    bytes.append(buf, got);
  return decode_fields(bytes, path);
}

} // namespace wb::cfd

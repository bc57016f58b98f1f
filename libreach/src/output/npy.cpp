// SPDX-License-Identifier: Apache-2.0
#include "reach/output/npy.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <string>

#include "reach/core/error.h"

namespace reach {

namespace {

static_assert(std::endian::native == std::endian::little, "npy writer assumes little-endian");

std::string header_for(const char* descr, const std::vector<Index>& shape) {
  std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    dict += std::to_string(shape[i]);
    if (shape.size() == 1 || i + 1 < shape.size()) dict += ",";
    if (i + 1 < shape.size()) dict += " ";
  }
  dict += "), }";
  // magic(6) + version(2) + length(2) + dict + padding + '\n' is a multiple of 64.
  std::size_t total = 10 + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict += '\n';
  return dict;
}

template <class T>
void write_array(const std::filesystem::path& path, std::span<const T> data,
                 const std::vector<Index>& shape, const char* descr) {
  Index count = 1;
  for (Index s : shape)
    count *= s;
  REACH_THROW_UNLESS(count == static_cast<Index>(data.size()), IoError,
                     "npy: shape holds " << count << " elements, data has " << data.size());
  std::string header = header_for(descr, shape);
  std::ofstream out(path, std::ios::binary);
  REACH_THROW_UNLESS(out, IoError, "cannot open " << path << " for writing");
  out.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char len_bytes[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(len_bytes, 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(data.data()),
            static_cast<std::streamsize>(data.size_bytes()));
  out.close();
  REACH_THROW_UNLESS(out, IoError, "writing " << path << " failed");
}

}  // namespace

void write_npy(const std::filesystem::path& path, std::span<const double> data,
               const std::vector<Index>& shape) {
  write_array(path, data, shape, "<f8");
}
void write_npy(const std::filesystem::path& path, std::span<const std::uint32_t> data,
               const std::vector<Index>& shape) {
  write_array(path, data, shape, "<u4");
}
void write_npy(const std::filesystem::path& path, std::span<const std::uint8_t> data,
               const std::vector<Index>& shape) {
  write_array(path, data, shape, "|u1");
}

NpyArray read_npy_double(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  REACH_THROW_UNLESS(in, IoError, "cannot open " << path);
  char prefix[10];
  in.read(prefix, 10);
  REACH_THROW_UNLESS(in && std::memcmp(prefix, "\x93NUMPY\x01\x00", 8) == 0, IoError,
                     path << " is not a version 1.0 .npy file");
  auto len = static_cast<std::size_t>(static_cast<unsigned char>(prefix[8]) |
                                      (static_cast<unsigned char>(prefix[9]) << 8));
  std::string header(len, '\0');
  in.read(header.data(), static_cast<std::streamsize>(len));
  REACH_THROW_UNLESS(header.find("'descr': '<f8'") != std::string::npos &&
                         header.find("'fortran_order': False") != std::string::npos,
                     IoError, path << ": only C-order float64 arrays are read, header " << header);
  NpyArray a;
  auto open = header.find("'shape': (");
  auto close = header.find(')', open);
  std::string dims = header.substr(open + 10, close - open - 10);
  Index count = 1;
  for (std::size_t pos = 0; pos < dims.size();) {
    auto comma = dims.find(',', pos);
    std::string item =
        dims.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    if (item.find_first_not_of(' ') != std::string::npos) {
      a.shape.push_back(std::stoll(item));
      count *= a.shape.back();
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  a.data.resize(static_cast<std::size_t>(count));
  in.read(reinterpret_cast<char*>(a.data.data()),
          static_cast<std::streamsize>(a.data.size() * sizeof(double)));
  REACH_THROW_UNLESS(in, IoError, path << ": truncated data");
  return a;
}

}  // namespace reach

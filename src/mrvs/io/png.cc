#include "mrvs/io/png.h"

#include <zlib.h>

#include <cstdint>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/io/json.h"

namespace mrvs::io {

namespace {

void Put32(std::string* out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out->push_back(static_cast<char>((v >> shift) & 0xff));
}

// One chunk: length, type, data, CRC-32 of type and data.
void Chunk(std::string* out, const char type[4], const std::string& data) {
  Put32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out->size();
  out->append(type, 4);
  out->append(data);
  const auto* bytes = reinterpret_cast<const Bytef*>(out->data() + start);
  Put32(out, static_cast<uint32_t>(crc32(0L, bytes, static_cast<uInt>(out->size() - start))));
}

}  // namespace

void WritePng(const std::string& path, const cv::Mat& image) {
  MRVS_CHECK(image.type() == CV_8UC1 || image.type() == CV_8UC3, "WritePng takes 8-bit grey or BGR images");
  const int channels = image.channels();
  const int width = image.cols, height = image.rows;
  // Scanlines, each after its filter byte (0: none), RGB in PNG's order.
  std::string raw;
  raw.reserve(static_cast<size_t>(height) * (1 + static_cast<size_t>(width) * channels));
  for (int y = 0; y < height; ++y) {
    raw.push_back('\0');
    const uint8_t* row = image.ptr<uint8_t>(y);
    if (channels == 1) {
      raw.append(reinterpret_cast<const char*>(row), static_cast<size_t>(width));
    } else {
      for (int x = 0; x < width; ++x) {
        raw.push_back(static_cast<char>(row[3 * x + 2]));
        raw.push_back(static_cast<char>(row[3 * x + 1]));
        raw.push_back(static_cast<char>(row[3 * x + 0]));
      }
    }
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<Bytef> packed(packed_size);
  if (compress2(packed.data(), &packed_size, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                Z_DEFAULT_COMPRESSION) != Z_OK)
    throw RunError("cannot write " + path + ": zlib could not compress the image");

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  Put32(&ihdr, static_cast<uint32_t>(width));
  Put32(&ihdr, static_cast<uint32_t>(height));
  ihdr.push_back(8);                                         // bits per sample
  ihdr.push_back(static_cast<char>(channels == 1 ? 0 : 2));  // grey, or RGB
  ihdr.append(std::string(3, '\0'));                         // deflate, adaptive filtering, no interlace
  Chunk(&png, "IHDR", ihdr);
  Chunk(&png, "IDAT", std::string(reinterpret_cast<const char*>(packed.data()), packed_size));
  Chunk(&png, "IEND", "");
  WriteFileAtomic(path, png);
}

}  // namespace mrvs::io

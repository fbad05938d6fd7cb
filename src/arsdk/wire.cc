#include "arsdk/wire.h"

#include <cstring>

namespace doac::arsdk {

void AppendFrame(const Frame& f, std::vector<uint8_t>* out) {
  const uint32_t size = static_cast<uint32_t>(kHeaderSize + f.payload.size());
  out->push_back(f.type);
  out->push_back(f.buffer);
  out->push_back(f.seq);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(size >> (8 * i)));
  out->insert(out->end(), f.payload.begin(), f.payload.end());
}

std::vector<uint8_t> EncodeFrame(const Frame& f) {
  std::vector<uint8_t> out;
  out.reserve(kHeaderSize + f.payload.size());
  AppendFrame(f, &out);
  return out;
}

std::vector<Frame> SplitDatagram(const uint8_t* data, size_t n, SplitStats* stats) {
  std::vector<Frame> frames;
  size_t pos = 0;
  while (pos < n) {
    const size_t left = n - pos;
    const uint8_t* h = data + pos;
    uint32_t size = 0;
    if (left >= kHeaderSize) {
      for (int i = 0; i < 4; ++i) size |= static_cast<uint32_t>(h[3 + i]) << (8 * i);
    }
    const bool ok = left >= kHeaderSize && h[0] >= kFrameAck && h[0] <= kFrameDataWithAck &&
                    size >= kHeaderSize && size <= left && size <= kMaxFrameSize;
    if (!ok) {
      if (stats) {
        ++stats->bad_frames;
        stats->dropped_bytes += left;
      }
      break;
    }
    Frame f;
    f.type = h[0];
    f.buffer = h[1];
    f.seq = h[2];
    f.payload.assign(h + kHeaderSize, h + size);
    frames.push_back(std::move(f));
    if (stats) ++stats->frames;
    pos += size;
  }
  return frames;
}

ArgWriter::ArgWriter(const CommandKey& key) {
  bytes_.reserve(16);
  Put(key.project);
  Put(key.cls);
  Put(key.id);
}

void ArgWriter::PutLe(uint64_t v, int n) {
  for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

void ArgWriter::Put(float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  PutLe(u, 4);
}

void ArgWriter::Put(double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  PutLe(u, 8);
}

void ArgWriter::Put(const std::string& v) {
  // An embedded NUL would end the string early on the wire: stop there.
  for (char c : v) {
    if (c == '\0') break;
    bytes_.push_back(static_cast<uint8_t>(c));
  }
  bytes_.push_back(0);
}

bool ArgReader::GetLe(uint64_t* v, int n) {
  if (remaining() < static_cast<size_t>(n)) return false;
  uint64_t u = 0;
  for (int i = 0; i < n; ++i) u |= static_cast<uint64_t>(p_[pos_ + i]) << (8 * i);
  pos_ += n;
  *v = u;
  return true;
}

bool ArgReader::Get(uint8_t* v) {
  uint64_t u;
  if (!GetLe(&u, 1)) return false;
  *v = static_cast<uint8_t>(u);
  return true;
}
bool ArgReader::Get(int8_t* v) {
  uint64_t u;
  if (!GetLe(&u, 1)) return false;
  *v = static_cast<int8_t>(static_cast<uint8_t>(u));
  return true;
}
bool ArgReader::Get(uint16_t* v) {
  uint64_t u;
  if (!GetLe(&u, 2)) return false;
  *v = static_cast<uint16_t>(u);
  return true;
}
bool ArgReader::Get(int16_t* v) {
  uint64_t u;
  if (!GetLe(&u, 2)) return false;
  *v = static_cast<int16_t>(static_cast<uint16_t>(u));
  return true;
}
bool ArgReader::Get(uint32_t* v) {
  uint64_t u;
  if (!GetLe(&u, 4)) return false;
  *v = static_cast<uint32_t>(u);
  return true;
}
bool ArgReader::Get(int32_t* v) {
  uint64_t u;
  if (!GetLe(&u, 4)) return false;
  *v = static_cast<int32_t>(static_cast<uint32_t>(u));
  return true;
}
bool ArgReader::Get(uint64_t* v) { return GetLe(v, 8); }
bool ArgReader::Get(int64_t* v) {
  uint64_t u;
  if (!GetLe(&u, 8)) return false;
  *v = static_cast<int64_t>(u);
  return true;
}
bool ArgReader::Get(float* v) {
  uint64_t u;
  if (!GetLe(&u, 4)) return false;
  const uint32_t w = static_cast<uint32_t>(u);
  std::memcpy(v, &w, 4);
  return true;
}
bool ArgReader::Get(double* v) {
  uint64_t u;
  if (!GetLe(&u, 8)) return false;
  std::memcpy(v, &u, 8);
  return true;
}
bool ArgReader::Get(std::string* v) {
  if (remaining() == 0) return false;
  const void* end = std::memchr(p_ + pos_, 0, remaining());
  if (!end) return false;
  const size_t len = static_cast<const uint8_t*>(end) - (p_ + pos_);
  v->assign(reinterpret_cast<const char*>(p_ + pos_), len);
  pos_ += len + 1;
  return true;
}

bool ReadCommandKey(const std::vector<uint8_t>& payload, CommandKey* key) {
  if (payload.size() < 4) return false;
  key->project = payload[0];
  key->cls = payload[1];
  key->id = static_cast<uint16_t>(payload[2] | payload[3] << 8);
  return true;
}

}  // namespace doac::arsdk

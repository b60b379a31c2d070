#include "mpi_protocol.h"

#include <cstring>
#include <stdexcept>

namespace stickslip::cli {

namespace {

class Writer {
 public:
  Writer& Int(std::int64_t v) {
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
    return *this;
  }
  Writer& Bytes(const std::string& s) {
    Int(static_cast<std::int64_t>(s.size()));
    bytes_ += s;
    return *this;
  }
  std::string bytes() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  std::int64_t Int() {
    std::int64_t v = 0;
    Need(sizeof v);
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string Bytes() {
    const std::int64_t n = Int();
    if (n < 0) Need(bytes_.size() + 1);
    Need(static_cast<size_t>(n));
    std::string s = bytes_.substr(pos_, static_cast<size_t>(n));
    pos_ += static_cast<size_t>(n);
    return s;
  }

 private:
  void Need(size_t n) const {
    if (pos_ + n > bytes_.size()) throw std::logic_error("distributed: short message");
  }
  const std::string& bytes_;
  size_t pos_{0};
};

}  // namespace

std::string EncodeRequest(const Request& r) {
  Writer w;
  w.Int(r.stage).Int(r.slots);
  for (std::int64_t t : r.times) w.Int(t);
  w.Int(r.steps).Int(r.want_more ? 1 : 0).Int(static_cast<std::int64_t>(r.done.size()));
  for (const Done& d : r.done) w.Int(d.index).Int(d.ok ? 1 : 0).Bytes(d.text);
  return w.bytes();
}

Request DecodeRequest(const std::string& bytes) {
  Reader in(bytes);
  Request r;
  r.stage = static_cast<long>(in.Int());
  r.slots = static_cast<int>(in.Int());
  for (std::int64_t& t : r.times) t = in.Int();
  r.steps = static_cast<long>(in.Int());
  r.want_more = in.Int() != 0;
  r.done.resize(static_cast<size_t>(in.Int()));
  for (Done& d : r.done) {
    d.index = static_cast<long>(in.Int());
    d.ok = in.Int() != 0;
    d.text = in.Bytes();
  }
  return r;
}

std::string EncodeBatch(long stage, const std::vector<long>& indices) {
  Writer w;
  w.Int(stage).Int(static_cast<std::int64_t>(indices.size()));
  for (long i : indices) w.Int(i);
  return w.bytes();
}

std::vector<long> DecodeBatch(const std::string& bytes) {
  Reader in(bytes);
  in.Int();  // the stage: rank 0 answers requests of the worker's stage only
  std::vector<long> indices(static_cast<size_t>(in.Int()));
  for (long& i : indices) i = static_cast<long>(in.Int());
  return indices;
}

std::string EncodeInt(long value) { return Writer().Int(value).bytes(); }

long DecodeInt(const std::string& bytes) { return static_cast<long>(Reader(bytes).Int()); }

}  // namespace stickslip::cli

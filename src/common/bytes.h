// Values as bytes and back, bit for bit (NaN, infinities and signed zeros included): how the
// results of work split over the ranks of an MPI job travel (cluster.h). Host byte order: every
// rank of a job runs the same binary on the same kind of machine (docs/cluster.md).
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

namespace quadtune {

/// Appends values to a byte string.
class ByteWriter {
 public:
  template <class T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void Put(const std::string& s) {
    Put(static_cast<std::uint64_t>(s.size()));
    out_ += s;
  }
  void Put(const std::vector<double>& v) {
    Put(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  template <int N>
  void Put(const Eigen::Matrix<double, N, 1>& v) {
    static_assert(N > 0, "fixed-size vectors only");
    for (int i = 0; i < N; ++i) Put(v[i]);
  }
  [[nodiscard]] const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

/// Reads what a ByteWriter wrote, in the same order. Throws std::logic_error on bytes that do
/// not hold what is asked (cut short, or a length beyond the end): a programming error, as the
/// bytes come from the same binary.
class ByteReader {
 public:
  /// Reads `in` in place: it must outlive the reader (a temporary is refused).
  explicit ByteReader(const std::string& in) : in_(in) {}
  explicit ByteReader(std::string&&) = delete;
  template <class T>
  void Get(T* v) {
    static_assert(std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>);
    Take(v, sizeof(T));
  }
  void Get(std::string* s) {
    const std::size_t n = Length(1);
    s->assign(in_, at_, n);
    at_ += n;
  }
  void Get(std::vector<double>* v) {
    const std::size_t n = Length(sizeof(double));
    v->resize(n);
    Take(v->data(), n * sizeof(double));
  }
  template <int N>
  void Get(Eigen::Matrix<double, N, 1>* v) {
    for (int i = 0; i < N; ++i) Get(&(*v)[i]);
  }
  /// Bytes not read yet.
  [[nodiscard]] std::size_t left() const { return in_.size() - at_; }
  /// Throws unless every byte was read.
  void ExpectEnd() const {
    if (at_ != in_.size()) throw std::logic_error("bytes: " + std::to_string(in_.size() - at_) + " bytes left over");
  }

 private:
  void Take(void* p, std::size_t n) {
    if (n > in_.size() - at_) throw std::logic_error("bytes: cut short");
    if (n > 0) std::memcpy(p, in_.data() + at_, n);
    at_ += n;
  }
  std::size_t Length(std::size_t item) {
    std::uint64_t n = 0;
    Get(&n);
    if (n > (in_.size() - at_) / item) throw std::logic_error("bytes: a length beyond the end");
    return static_cast<std::size_t>(n);
  }
  const std::string& in_;
  std::size_t at_ = 0;
};

}  // namespace quadtune

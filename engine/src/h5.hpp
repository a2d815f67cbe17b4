// A thin RAII layer over the HDF5 C API (HDF5 1.10): just what the run files need.
// Every failure throws std::runtime_error naming the file and object.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

namespace dst::h5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t id() const { return id_; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

void SilenceErrors();
Handle CreateFile(const std::string& path);
// How a new file indexes its chunks. kDefault: HDF5's default B-tree nodes, sized
// for datasets of many chunks (the run file). kSmallest: the smallest nodes
// (istore_k 1) for datasets of one chunk each: the end state's metadata falls from
// 40 to 14 of its 94 KB at 948 disks. Both are the format every HDF5 reads: the
// 1.8 and 1.10 formats, which index one chunk more compactly still, gave images
// (FileImage) that HDF5 then refused to open (a metadata checksum error).
enum class ChunkIndex { kDefault, kSmallest };

// An HDF5 file held in memory (core driver, no backing store): nothing touches the
// disk until FileImage() is written out by the caller, so a full disk can never
// leave HDF5 half-way through a write.
Handle CreateInMemoryFile(const std::string& name, ChunkIndex chunk_index = ChunkIndex::kDefault);
std::vector<unsigned char> FileImage(hid_t file);
Handle OpenFileReadOnly(const std::string& path);
Handle CreateGroup(hid_t loc, const std::string& name);
Handle OpenGroup(hid_t loc, const std::string& name);
bool Exists(hid_t loc, const std::string& path);
// Whether loc/name is a group (false for a dataset or nothing).
bool IsGroup(hid_t loc, const std::string& name);
// loc/name becomes a second name of the object target_loc/target (H5MD shares
// step and time this way).
void HardLink(hid_t target_loc, const std::string& target, hid_t loc, const std::string& name);
// The H5MD `unit` attribute of the dataset loc/dataset (a fixed-length string, as
// every string of the run file, so the content checksum sees its bytes).
void DatasetUnit(hid_t loc, const std::string& dataset, const std::string& unit);

// How an array dataset is stored. kCompressLarge: arrays of 4096 numbers or more
// chunked and deflated, smaller ones contiguous (the run file: its trajectories are
// what is large). kShuffleDeflate: every non-empty array chunked, byte-shuffled and
// deflated (the end state, committed to git: arrays of ~1000 doubles, whose
// shuffled exponent bytes compress where the plain bytes barely do).
enum class Storage { kCompressLarge, kShuffleDeflate };

void WriteDoubles(hid_t loc, const std::string& name, const std::vector<double>& v,
                  const std::vector<hsize_t>& dims = {}, Storage storage = Storage::kCompressLarge);
void WriteInts(hid_t loc, const std::string& name, const std::vector<long long>& v,
               const std::vector<hsize_t>& dims = {}, Storage storage = Storage::kCompressLarge);
void WriteString(hid_t loc, const std::string& name, const std::string& value);
void WriteScalar(hid_t loc, const std::string& name, double value);
void WriteScalarInt(hid_t loc, const std::string& name, long long value);

void AttrString(hid_t obj, const std::string& name, const std::string& value);
void AttrDouble(hid_t obj, const std::string& name, double value);
void AttrInt(hid_t obj, const std::string& name, long long value);
void AttrInts(hid_t obj, const std::string& name, const std::vector<long long>& v);
void AttrStrings(hid_t obj, const std::string& name, const std::vector<std::string>& v);

std::vector<double> ReadDoubles(hid_t loc, const std::string& name);
std::vector<long long> ReadInts(hid_t loc, const std::string& name);
std::string ReadString(hid_t loc, const std::string& name);
double ReadScalar(hid_t loc, const std::string& name);
long long ReadScalarInt(hid_t loc, const std::string& name);
std::string ReadAttrString(hid_t obj, const std::string& name);
double ReadAttrDouble(hid_t obj, const std::string& name);
long long ReadAttrInt(hid_t obj, const std::string& name);
bool HasAttr(hid_t obj, const std::string& name);

// A digest of everything stored in the file: every group's and dataset's path,
// every attribute (except the root attribute named skip_root_attribute, where the
// digest itself is kept) and every dataset's values, as raw bytes of their file
// types, walked in name order. "fnv1a64:" then 16 hex digits. A value HDF5 cannot
// read (a corrupt chunk) throws.
std::string ContentDigest(hid_t file, const std::string& skip_root_attribute);

}  // namespace dst::h5

#include "h5.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>

#include <fmt/format.h>

namespace dst::h5 {

namespace {

[[noreturn]] void Fail(const std::string& what) { throw std::runtime_error("HDF5: " + what); }

hid_t Check(hid_t id, const std::string& what) {
  if (id < 0) Fail(what);
  return id;
}
void Check(herr_t status, const char* op, const std::string& name) {
  if (status < 0) Fail(fmt::format("{} '{}' failed", op, name));
}

Handle Space(const std::vector<hsize_t>& dims) {
  return Handle(Check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                      "dataspace"),
                H5Sclose);
}

template <class T>
void WriteArray(hid_t loc, const std::string& name, const std::vector<T>& v,
                std::vector<hsize_t> dims, hid_t file_type, hid_t mem_type, Storage storage) {
  if (dims.empty()) dims = {static_cast<hsize_t>(v.size())};
  Handle space = Space(dims);
  Handle plist(Check(H5Pcreate(H5P_DATASET_CREATE), "plist"), H5Pclose);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  const bool compress = storage == Storage::kShuffleDeflate ? total > 0 : total >= 4096;
  if (compress) {
    // Large arrays are chunked and compressed; trajectories compress well.
    std::vector<hsize_t> chunk = dims;
    hsize_t rest = 1;
    for (std::size_t k = 1; k < chunk.size(); ++k) rest *= chunk[k];
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 65536 / std::max<hsize_t>(1, rest)));
    Check(H5Pset_chunk(plist, static_cast<int>(chunk.size()), chunk.data()), "chunk", name);
    // The shuffle filter must come first: it regroups the bytes deflate then sees.
    if (storage == Storage::kShuffleDeflate) Check(H5Pset_shuffle(plist), "shuffle filter", name);
    H5Pset_deflate(plist, storage == Storage::kShuffleDeflate ? 9 : 4);
  }
  Handle ds(Check(H5Dcreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, plist, H5P_DEFAULT),
                  "create dataset " + name),
            H5Dclose);
  if (!v.empty()) Check(H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "write", name);
}

Handle StringType(std::size_t len) {
  Handle t(Check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  H5Tset_size(t, len == 0 ? 1 : len);
  H5Tset_strpad(t, H5T_STR_NULLTERM);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

}  // namespace

void SilenceErrors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

Handle CreateFile(const std::string& path) {
  SilenceErrors();
  return Handle(Check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                      "cannot create " + path),
                H5Fclose);
}

Handle CreateInMemoryFile(const std::string& name, ChunkIndex chunk_index) {
  SilenceErrors();
  Handle fapl(Check(H5Pcreate(H5P_FILE_ACCESS), "file access plist"), H5Pclose);
  if (H5Pset_fapl_core(fapl, 1 << 20, /*backing_store=*/0) < 0) Fail("core driver");
  Handle fcpl(Check(H5Pcreate(H5P_FILE_CREATE), "file creation plist"), H5Pclose);
  if (chunk_index == ChunkIndex::kSmallest && H5Pset_istore_k(fcpl, 1) < 0) Fail("chunk index size");
  return Handle(Check(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl, fapl),
                      "cannot create in-memory file " + name),
                H5Fclose);
}

std::vector<unsigned char> FileImage(hid_t file) {
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) Fail("flush of the in-memory file");
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size <= 0) Fail("file image size");
  std::vector<unsigned char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file, image.data(), image.size()) != size) Fail("file image");
  return image;
}

Handle OpenFileReadOnly(const std::string& path) {
  SilenceErrors();
  return Handle(Check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
                      "cannot open " + path + " (missing, truncated or not HDF5)"),
                H5Fclose);
}

Handle CreateGroup(hid_t loc, const std::string& name) {
  return Handle(Check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      "create group " + name),
                H5Gclose);
}

Handle OpenGroup(hid_t loc, const std::string& name) {
  return Handle(Check(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "missing group " + name), H5Gclose);
}

bool IsGroup(hid_t loc, const std::string& name) {
  H5O_info_t info;
  if (H5Oget_info_by_name(loc, name.c_str(), &info, H5P_DEFAULT) < 0) return false;
  return info.type == H5O_TYPE_GROUP;
}

void HardLink(hid_t target_loc, const std::string& target, hid_t loc, const std::string& name) {
  Check(H5Lcreate_hard(target_loc, target.c_str(), loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
        "hard link to", target);
}

void DatasetUnit(hid_t loc, const std::string& dataset, const std::string& unit) {
  Handle ds(Check(H5Dopen2(loc, dataset.c_str(), H5P_DEFAULT), "missing dataset " + dataset), H5Dclose);
  AttrString(ds, "unit", unit);
}

bool Exists(hid_t loc, const std::string& path) {
  // Check each component: H5Lexists fails on a missing intermediate group.
  std::size_t pos = 0;
  while (true) {
    const std::size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (!prefix.empty() && H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

void WriteDoubles(hid_t loc, const std::string& name, const std::vector<double>& v,
                  const std::vector<hsize_t>& dims, Storage storage) {
  WriteArray(loc, name, v, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, storage);
}

void WriteInts(hid_t loc, const std::string& name, const std::vector<long long>& v,
               const std::vector<hsize_t>& dims, Storage storage) {
  WriteArray(loc, name, v, dims, H5T_STD_I64LE, H5T_NATIVE_LLONG, storage);
}

void WriteString(hid_t loc, const std::string& name, const std::string& value) {
  Handle type = StringType(value.size() + 1);
  Handle space(Check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle ds(Check(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  "create dataset " + name),
            H5Dclose);
  Check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, value.c_str()), "write", name);
}

namespace {
// A scalar dataset of file type file_type, written from *value of memory type mem_type.
void WriteScalarOfType(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const void* value) {
  Handle space(Check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle ds(Check(H5Dcreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  "create dataset " + name),
            H5Dclose);
  Check(H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, value), "write", name);
}
}  // namespace

void WriteScalar(hid_t loc, const std::string& name, double value) {
  WriteScalarOfType(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void WriteScalarInt(hid_t loc, const std::string& name, long long value) {
  WriteScalarOfType(loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &value);
}

void AttrString(hid_t obj, const std::string& name, const std::string& value) {
  Handle type = StringType(value.size() + 1);
  Handle space(Check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle a(Check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                 "create attribute " + name),
           H5Aclose);
  Check(H5Awrite(a, type, value.c_str()), "write attribute", name);
}

void AttrDouble(hid_t obj, const std::string& name, double value) {
  Handle space(Check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle a(Check(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT),
                 "create attribute " + name),
           H5Aclose);
  Check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "write attribute", name);
}

void AttrInt(hid_t obj, const std::string& name, long long value) {
  Handle space(Check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle a(Check(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT),
                 "create attribute " + name),
           H5Aclose);
  Check(H5Awrite(a, H5T_NATIVE_LLONG, &value), "write attribute", name);
}

void AttrInts(hid_t obj, const std::string& name, const std::vector<long long>& v) {
  Handle space = Space({static_cast<hsize_t>(v.size())});
  Handle a(Check(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT),
                 "create attribute " + name),
           H5Aclose);
  Check(H5Awrite(a, H5T_NATIVE_LLONG, v.data()), "write attribute", name);
}

void AttrStrings(hid_t obj, const std::string& name, const std::vector<std::string>& v) {
  std::size_t len = 1;
  for (const auto& s : v) len = std::max(len, s.size() + 1);
  std::string buffer(len * v.size(), '\0');
  for (std::size_t k = 0; k < v.size(); ++k) buffer.replace(k * len, v[k].size(), v[k]);
  Handle type = StringType(len);
  Handle space = Space({static_cast<hsize_t>(v.size())});
  Handle a(Check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                 "create attribute " + name),
           H5Aclose);
  Check(H5Awrite(a, type, buffer.data()), "write attribute", name);
}

namespace {
template <class T>
std::vector<T> ReadArray(hid_t loc, const std::string& name, hid_t mem_type) {
  Handle ds(Check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "missing dataset " + name), H5Dclose);
  Handle space(Check(H5Dget_space(ds), "space of " + name), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) Fail("bad extent of " + name);
  std::vector<T> v(static_cast<std::size_t>(n));
  if (n > 0) Check(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "read", name);
  return v;
}
}  // namespace

std::vector<double> ReadDoubles(hid_t loc, const std::string& name) {
  return ReadArray<double>(loc, name, H5T_NATIVE_DOUBLE);
}
std::vector<long long> ReadInts(hid_t loc, const std::string& name) {
  return ReadArray<long long>(loc, name, H5T_NATIVE_LLONG);
}
double ReadScalar(hid_t loc, const std::string& name) {
  auto v = ReadDoubles(loc, name);
  if (v.size() != 1) Fail("expected a scalar at " + name);
  return v[0];
}
long long ReadScalarInt(hid_t loc, const std::string& name) {
  auto v = ReadInts(loc, name);
  if (v.size() != 1) Fail("expected a scalar at " + name);
  return v[0];
}

std::string ReadString(hid_t loc, const std::string& name) {
  Handle ds(Check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "missing dataset " + name), H5Dclose);
  Handle type(Check(H5Dget_type(ds), "type of " + name), H5Tclose);
  const std::size_t len = H5Tget_size(type);
  std::string buffer(len, '\0');
  Handle mem = StringType(len);
  Check(H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), "read", name);
  return std::string(buffer.c_str());
}

bool HasAttr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

std::string ReadAttrString(hid_t obj, const std::string& name) {
  Handle a(Check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "missing attribute " + name), H5Aclose);
  Handle type(Check(H5Aget_type(a), "type of attribute " + name), H5Tclose);
  const std::size_t len = H5Tget_size(type);
  std::string buffer(len, '\0');
  Handle mem = StringType(len);
  Check(H5Aread(a, mem, buffer.data()), "read attribute", name);
  return std::string(buffer.c_str());
}

double ReadAttrDouble(hid_t obj, const std::string& name) {
  Handle a(Check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "missing attribute " + name), H5Aclose);
  double v = 0;
  Check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "read attribute", name);
  return v;
}

long long ReadAttrInt(hid_t obj, const std::string& name) {
  Handle a(Check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "missing attribute " + name), H5Aclose);
  long long v = 0;
  Check(H5Aread(a, H5T_NATIVE_LLONG, &v), "read attribute", name);
  return v;
}

namespace {

// FNV-1a, 64 bit: a few lines, no dependency, and any flipped byte changes it.
class Fnv1a64 {
 public:
  void Add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < size; ++k) {
      hash_ ^= bytes[k];
      hash_ *= 1099511628211ull;
    }
  }
  void Add(const std::string& text) {
    Add(text.data(), text.size());
    Add("", 1);  // a terminator, so "ab"+"c" and "a"+"bc" differ
  }
  void AddSize(std::uint64_t n) { Add(&n, sizeof n); }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037ull;
};

std::vector<std::string> AttributeNames(hid_t obj) {
  std::vector<std::string> names;
  hsize_t index = 0;
  const auto collect = [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->push_back(name);
    return 0;
  };
  Check(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &index, collect, &names), "list attributes of", "object");
  return names;
}

std::vector<std::string> LinkNames(hid_t group) {
  H5G_info_t info;
  Check(H5Gget_info(group, &info), "list", "group");
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t len = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (len < 0) Fail("link name");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    names.push_back(std::move(name));
  }
  return names;
}

// Raw bytes of n elements of type, read by read(type, buffer) with no conversion.
template <class Read>
void AddRawValues(Fnv1a64* digest, hid_t type, hssize_t n, const std::string& what, Read&& read) {
  if (n < 0) Fail("bad extent of " + what);
  const std::size_t size = H5Tget_size(type) * static_cast<std::size_t>(n);
  digest->AddSize(size);
  if (size == 0) return;
  std::vector<unsigned char> raw(size);
  if (read(type, raw.data()) < 0) Fail("read " + what + " (corrupt?)");
  digest->Add(raw.data(), raw.size());
}

void AddAttributes(Fnv1a64* digest, hid_t obj, const std::string& path, const std::string& skip) {
  for (const std::string& name : AttributeNames(obj)) {
    if (name == skip) continue;
    digest->Add(name);
    Handle a(Check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "attribute " + path + name), H5Aclose);
    Handle type(Check(H5Aget_type(a), "type of attribute " + name), H5Tclose);
    Handle space(Check(H5Aget_space(a), "space of attribute " + name), H5Sclose);
    AddRawValues(digest, type, H5Sget_simple_extent_npoints(space), "attribute " + path + name,
                 [&](hid_t t, void* buffer) { return H5Aread(a, t, buffer); });
  }
}

void AddObject(Fnv1a64* digest, hid_t parent, const std::string& name, const std::string& path) {
  Handle obj(Check(H5Oopen(parent, name.c_str(), H5P_DEFAULT), "open " + path), H5Oclose);
  digest->Add(path);
  AddAttributes(digest, obj, path + "@", "");
  if (H5Iget_type(obj) == H5I_DATASET) {
    Handle type(Check(H5Dget_type(obj), "type of " + path), H5Tclose);
    Handle space(Check(H5Dget_space(obj), "space of " + path), H5Sclose);
    AddRawValues(digest, type, H5Sget_simple_extent_npoints(space), path,
                 [&](hid_t t, void* buffer) { return H5Dread(obj, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer); });
  } else if (H5Iget_type(obj) == H5I_GROUP) {
    for (const std::string& child : LinkNames(obj)) AddObject(digest, obj, child, path + "/" + child);
  }
}

}  // namespace

std::string ContentDigest(hid_t file, const std::string& skip_root_attribute) {
  Fnv1a64 digest;
  AddAttributes(&digest, file, "/@", skip_root_attribute);
  for (const std::string& child : LinkNames(file)) AddObject(&digest, file, child, "/" + child);
  return fmt::format("fnv1a64:{:016x}", digest.value());
}

}  // namespace dst::h5

#include "run_file_parts.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "dst/version.hpp"

namespace dst {

namespace {

// /h5md/author name of a file whose writer was not told who ran it.
constexpr const char* kUnknownAuthor = "unknown";

// Writes bytes to path with every error checked (EFBIG, ENOSPC, EACCES...), then
// fsyncs, so a rename afterwards publishes only complete files.
void WriteBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot create {}: {}", path, std::strerror(errno)));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(fmt::format("cannot write {}: {} (disk full or read-only?)", path,
                                           std::strerror(err)));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
}

}  // namespace

bool IsRegularFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

ContentChecksum VerifyContentChecksum(hid_t file, const std::string& path) {
  if (!h5::HasAttr(file, kContentChecksumAttribute)) return ContentChecksum::kAbsent;
  const std::string stored = h5::ReadAttrString(file, kContentChecksumAttribute);
  std::string actual;
  try {
    actual = h5::ContentDigest(file, kContentChecksumAttribute);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: corrupt: {}", path, e.what()));
  }
  if (stored != actual)
    throw std::runtime_error(fmt::format("{}: corrupt: its contents give checksum {}, the file says {}", path,
                                         actual, stored));
  return ContentChecksum::kVerified;
}

void WriteFileHeader(hid_t file, const char* schema, int schema_version, const std::string& author) {
  h5::AttrString(file, "schema", schema);
  h5::AttrInt(file, "schema_version", schema_version);
  h5::Handle h5md = h5::CreateGroup(file, "h5md");
  h5::AttrInts(h5md, "version", {1, 1});
  h5::Handle author_group = h5::CreateGroup(h5md, "author");
  h5::AttrString(author_group, "name", author.empty() ? kUnknownAuthor : author);
  h5::Handle creator = h5::CreateGroup(h5md, "creator");
  h5::AttrString(creator, "name", "dst");
  h5::AttrString(creator, "version", kGitDescribe);
}

void WriteParameters(hid_t file, const Provenance& p) {
  h5::Handle g = h5::CreateGroup(file, "parameters");
  h5::WriteString(g, "resolved_yaml", p.resolved_yaml);
  h5::AttrString(g, "config_hash", p.config_hash);
  h5::AttrString(g, "git_describe", p.git_describe.empty() ? kGitDescribe : p.git_describe);
  h5::AttrString(g, "command_line", p.command_line);
  h5::AttrInt(g, "seed", static_cast<long long>(p.seed));
}

void ReadParameters(hid_t file, Provenance* p) {
  {
    h5::Handle g = h5::OpenGroup(file, "parameters");
    p->resolved_yaml = h5::ReadString(g, "resolved_yaml");
    p->config_hash = h5::ReadAttrString(g, "config_hash");
    p->git_describe = h5::ReadAttrString(g, "git_describe");
    p->command_line = h5::ReadAttrString(g, "command_line");
    p->seed = static_cast<std::uint64_t>(h5::ReadAttrInt(g, "seed"));
  }
  if (h5::Exists(file, "h5md/author")) {
    h5::Handle author = h5::OpenGroup(file, "h5md/author");
    if (h5::HasAttr(author, "name")) p->author = h5::ReadAttrString(author, "name");
  }
}

void PublishFile(const std::string& path, const std::function<void(hid_t file)>& build,
                 h5::ChunkIndex chunk_index) {
  const std::string part = path + ".part";
  try {
    std::vector<unsigned char> image;
    {
      h5::Handle file = h5::CreateInMemoryFile(part, chunk_index);
      build(file);
      // Last, over everything above: a reader recomputes it (VerifyContentChecksum).
      h5::AttrString(file, kContentChecksumAttribute, h5::ContentDigest(file, kContentChecksumAttribute));
      image = h5::FileImage(file);
    }
    WriteBytes(part, image);
    std::filesystem::rename(part, path);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(part, ignored);
    throw std::runtime_error(fmt::format("writing {}: {}", path, e.what()));
  }
}

}  // namespace dst

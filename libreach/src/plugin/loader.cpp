// SPDX-License-Identifier: Apache-2.0
#include <dlfcn.h>
#include <elf.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "reach/core/error.h"
#include "reach/plugin/author.h"
#include "reach/plugin/host.h"

namespace fs = std::filesystem;

namespace reach {

namespace {

using EntryPoint = int (*)(Registry*, int);

fs::path own_library_directory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&own_library_directory), &info) == 0 ||
      info.dli_fname == nullptr)
    return {};
  std::error_code ec;
  fs::path p = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path() : p.parent_path();
}

#if defined(__x86_64__)
constexpr Elf64_Half kMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr Elf64_Half kMachine = EM_AARCH64;
#else
constexpr Elf64_Half kMachine = EM_NONE;  // not checked
#endif

// dlopen maps a library's segments as its headers say; those beyond the end of a truncated file
// are mapped too, and touching them kills the process with SIGBUS (issue 30). So a library is
// read first: a 64-bit ELF shared object of this machine whose headers and segments lie inside
// the file.
void check_elf(const fs::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  REACH_THROW_UNLESS(in && !ec, PluginError, "cannot load plugin " << file << ": cannot read it");
  auto read_at = [&](std::uint64_t offset, void* out, std::size_t bytes) {
    in.seekg(static_cast<std::streamoff>(offset));
    in.read(static_cast<char*>(out), static_cast<std::streamsize>(bytes));
    return static_cast<bool>(in);
  };
  auto inside = [&](std::uint64_t offset, std::uint64_t bytes) {
    return offset <= size && bytes <= size - offset;
  };
  Elf64_Ehdr h{};
  const bool has_header = size >= sizeof h && read_at(0, &h, sizeof h);
  REACH_THROW_UNLESS(has_header && std::memcmp(h.e_ident, ELFMAG, SELFMAG) == 0, PluginError,
                     "cannot load plugin " << file << ": not an ELF shared library ("
                                           << (size < sizeof h ? "truncated: " : "") << size
                                           << " bytes, no ELF header)");
  REACH_THROW_UNLESS(h.e_ident[EI_CLASS] == ELFCLASS64 && h.e_ident[EI_DATA] == ELFDATA2LSB &&
                         h.e_type == ET_DYN && (kMachine == EM_NONE || h.e_machine == kMachine),
                     PluginError,
                     "cannot load plugin " << file
                                           << ": not a 64-bit little-endian shared library for "
                                              "this machine (ELF class "
                                           << int(h.e_ident[EI_CLASS]) << ", type " << h.e_type
                                           << ", machine " << h.e_machine << ")");
  const std::uint64_t phdrs = std::uint64_t{h.e_phnum} * sizeof(Elf64_Phdr);
  REACH_THROW_UNLESS(h.e_phentsize == sizeof(Elf64_Phdr) && inside(h.e_phoff, phdrs), PluginError,
                     "cannot load plugin " << file << ": truncated or damaged (its program "
                                           << "headers lie beyond the end of the file, " << size
                                           << " bytes)");
  const std::uint64_t shdrs = std::uint64_t{h.e_shnum} * h.e_shentsize;
  REACH_THROW_UNLESS(h.e_shoff == 0 || inside(h.e_shoff, shdrs), PluginError,
                     "cannot load plugin " << file << ": truncated (its section header table "
                                           << "ends at byte " << h.e_shoff + shdrs
                                           << ", the file has " << size << " bytes)");
  for (Elf64_Half i = 0; i < h.e_phnum; ++i) {
    Elf64_Phdr p{};
    REACH_THROW_UNLESS(read_at(h.e_phoff + std::uint64_t{i} * sizeof p, &p, sizeof p), PluginError,
                       "cannot load plugin " << file << ": cannot read its program headers");
    if (p.p_type != PT_LOAD && p.p_type != PT_DYNAMIC) continue;
    REACH_THROW_UNLESS(inside(p.p_offset, p.p_filesz), PluginError,
                       "cannot load plugin " << file << ": truncated (segment " << i
                                             << " ends at byte " << p.p_offset + p.p_filesz
                                             << ", the file has " << size << " bytes)");
  }
}

// A name from a spec may hold a NUL (which would end the message) or terminal control codes.
std::string printable(const std::string& name) {
  std::string out;
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
      continue;
    }
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\u%04x", u);
    out += buf;
  }
  return out;
}

// Only a regular file is opened: the status is read first, so a FIFO never blocks the open.
void check_regular_file(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  std::string what;
  switch (st.type()) {
    case fs::file_type::regular:
      return;
    case fs::file_type::not_found:
      what = "no such file";
      break;
    case fs::file_type::directory:
      what = "it is a directory, not a plugin library (give the .so file in it)";
      break;
    case fs::file_type::fifo:
      what = "it is a FIFO, not a plugin library";
      break;
    case fs::file_type::socket:
      what = "it is a socket, not a plugin library";
      break;
    case fs::file_type::character:
    case fs::file_type::block:
      what = "it is a device, not a plugin library";
      break;
    default:
      what = ec ? ec.message() : "not a regular file";
  }
  REACH_THROW(PluginError, "cannot load plugin " << path.string() << ": " << what);
}

}  // namespace

void PluginLoader::check_name(const std::string& name) {
  // The name becomes a file name: a path separator or ".." would look elsewhere (issue 30).
  const bool plain = !name.empty() && name.size() <= 64 &&
                     std::isalnum(static_cast<unsigned char>(name[0])) &&
                     std::all_of(name.begin(), name.end(), [](char c) {
                       return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
                     });
  REACH_THROW_UNLESS(plain, PluginError,
                     "invalid plugin name '" << printable(name)
                                             << "': a plugin name is 1 to 64 letters, digits, "
                                                "'_' and '-', starting with a letter or digit");
}

PluginLoader::PluginLoader(Registry& registry, std::vector<fs::path> search_path)
    : registry_(registry), search_path_(std::move(search_path)) {}

std::vector<fs::path> PluginLoader::default_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("REACH_PLUGIN_PATH")) {
    std::stringstream s(env);
    std::string dir;
    while (std::getline(s, dir, ':'))
      if (!dir.empty()) out.emplace_back(dir);
  }
  const fs::path lib = own_library_directory();
  if (!lib.empty()) out.push_back(lib / "reach" / "plugins");
#if defined(REACH_BUILD_PLUGIN_DIR) && defined(REACH_BUILD_LIBRARY_DIR)
  // The build tree's plugins, for a libreach that runs from the build tree; an installed copy
  // never looks into the tree it was built in.
  std::error_code ec;
  if (!lib.empty() && fs::equivalent(lib, REACH_BUILD_LIBRARY_DIR, ec))
    out.emplace_back(REACH_BUILD_PLUGIN_DIR);
#endif
  return out;
}

std::string PluginLoader::file_name(const std::string& name) {
  check_name(name);
  return "reach-plugin-" + name + ".so";
}

const PluginInfo& PluginLoader::load_file(const fs::path& path) {
  const std::string file = path.string();
  check_regular_file(path);
  check_elf(path);
  // RTLD_LOCAL keeps one plugin's symbols from resolving another's.
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    REACH_THROW(PluginError,
                "cannot load plugin " << file << ": " << (why ? why : "dlopen failed"));
  }
  ::dlerror();
  auto entry = reinterpret_cast<EntryPoint>(::dlsym(handle, REACH_PLUGIN_ENTRY_NAME));
  if (entry == nullptr) {
    ::dlclose(handle);
    REACH_THROW(PluginError, "plugin " << file << " has no entry point '" << REACH_PLUGIN_ENTRY_NAME
                                       << "' (define it with REACH_PLUGIN_ENTRY, see "
                                          "plugins/README.md)");
  }
  Registry staging;
  int plugin_abi = 0;
  try {
    plugin_abi = entry(&staging, kPluginAbiVersion);
  } catch (const std::exception& e) {
    REACH_THROW(PluginError, "plugin " << file << " failed while registering: " << e.what());
  } catch (...) {
    REACH_THROW(PluginError, "plugin " << file << " failed while registering (unknown exception)");
  }
  REACH_THROW_UNLESS(plugin_abi == kPluginAbiVersion, PluginError,
                     "plugin " << file << " was built for plugin ABI version " << plugin_abi
                               << ", this reach has version " << kPluginAbiVersion
                               << " (rebuild the plugin against this libreach)");
  auto plugins = staging.plugins();
  REACH_THROW_UNLESS(plugins.size() == 1, PluginError,
                     "plugin " << file << " must declare itself once with add_plugin(), it did "
                               << plugins.size() << " times");
  PluginInfo info = *plugins.front();
  info.path = file;
  Registry named;
  named.add_plugin(info);
  for (const TypeEntry* e : staging.all())
    named.add(*e);
  try {
    registry_.merge(std::move(named));
  } catch (const PluginError& e) {
    REACH_THROW(PluginError, "plugin " << file << " refused: " << e.what());
  }
  // The handle stays open: the registry now holds the plugin's factories.
  return *registry_.plugin(info.name);
}

const PluginInfo& PluginLoader::require(const std::string& name) {
  check_name(name);
  if (const PluginInfo* p = registry_.plugin(name)) return *p;
  for (const auto& dir : search_path_) {
    const fs::path candidate = dir / file_name(name);
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) continue;
    const PluginInfo& info = load_file(candidate);
    REACH_THROW_UNLESS(info.name == name, PluginError,
                       "plugin file " << candidate.string() << " declares plugin '" << info.name
                                      << "', expected '" << name << "'");
    return info;
  }
  std::string dirs;
  for (const auto& d : search_path_)
    dirs += (dirs.empty() ? "" : ", ") + d.string();
  REACH_THROW(PluginError, "plugin '" << name << "' not found: no " << file_name(name) << " in "
                                      << (dirs.empty() ? "(empty search path)" : dirs)
                                      << " (set REACH_PLUGIN_PATH or use --plugin FILE)");
}

std::vector<fs::path> PluginLoader::available() const {
  std::vector<fs::path> out;
  std::set<std::string> seen;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> here;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string f = e.path().filename().string();
      if (f.rfind("reach-plugin-", 0) == 0 && e.path().extension() == ".so")
        here.push_back(e.path());
    }
    std::sort(here.begin(), here.end());
    for (const auto& p : here)
      if (seen.insert(p.filename().string()).second) out.push_back(p);
  }
  return out;
}

}  // namespace reach

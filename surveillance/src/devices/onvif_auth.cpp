// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/onvif_auth.h"

#include <openssl/evp.h>
#include <openssl/rand.h>
#include <sys/stat.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>

#include "reach/core/error.h"
#include "reach/surveillance/devices/device_error.h"

namespace reach::surveillance::onvif {

std::string base64_encode(std::span<const std::uint8_t> bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3), '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()), bytes.data(),
                                static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::vector<std::uint8_t> base64_decode(const std::string& text) {
  std::string t;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) t += c;
  if (t.size() % 4 != 0) throw DeviceError("malformed Base64 (length not a multiple of 4)");
  std::vector<std::uint8_t> out(t.size() / 4 * 3);
  const int n = EVP_DecodeBlock(out.data(), reinterpret_cast<const unsigned char*>(t.data()),
                                static_cast<int>(t.size()));
  if (n < 0) throw DeviceError("malformed Base64");
  std::size_t len = static_cast<std::size_t>(n);
  // EVP_DecodeBlock keeps the padding's zero bytes. At most two '=' end a Base64 text; more
  // would have taken len below 0 ("====" asked for 2^64 bytes).
  std::size_t padding = 0;
  for (std::size_t i = t.size(); i > 0 && t[i - 1] == '='; --i)
    ++padding;
  if (padding > 2 || padding > len) throw DeviceError("malformed Base64 (padding)");
  out.resize(len - padding);
  return out;
}

std::vector<std::uint8_t> random_bytes(std::size_t n) {
  std::vector<std::uint8_t> b(n);
  if (RAND_bytes(b.data(), static_cast<int>(n)) != 1)
    throw DeviceError("no random bytes from OpenSSL");
  return b;
}

namespace {
std::vector<std::uint8_t> digest_bytes(const char* algorithm, std::span<const std::uint8_t> data) {
  const EVP_MD* md = EVP_get_digestbyname(algorithm);
  if (md == nullptr) throw DeviceError(std::string("unknown digest ") + algorithm);
  unsigned char out[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(data.data(), data.size(), out, &len, md, nullptr) != 1)
    throw DeviceError(std::string("digest failed: ") + algorithm);
  return {out, out + len};
}
std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}
}  // namespace

std::string password_digest(const std::string& nonce_base64, const std::string& created,
                            const std::string& password) {
  std::vector<std::uint8_t> data = base64_decode(nonce_base64);
  data.insert(data.end(), created.begin(), created.end());
  data.insert(data.end(), password.begin(), password.end());
  return base64_encode(digest_bytes("SHA1", data));
}

std::string xsd_datetime(std::chrono::system_clock::time_point t, bool milliseconds) {
  const auto secs = std::chrono::time_point_cast<std::chrono::seconds>(t);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(t - secs).count();
  const std::time_t tt = std::chrono::system_clock::to_time_t(secs);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  std::string s = buf;
  if (milliseconds) {
    std::snprintf(buf, sizeof buf, ".%03d", static_cast<int>(ms));
    s += buf;
  }
  return s + "Z";
}

std::chrono::system_clock::time_point parse_xsd_datetime(const std::string& text) {
  std::tm tm{};
  int consumed = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &consumed) != 6)
    throw DeviceError("not an xsd:dateTime: '" + text + "'");
  // In range before the arithmetic: system_clock counts nanoseconds, so years past 2262 (or
  // before 1677) overflow it (the fuzzer found a year of 10^9 in GetSystemDateAndTime).
  if (tm.tm_year < 1970 || tm.tm_year > 2200 || tm.tm_mon < 1 || tm.tm_mon > 12 || tm.tm_mday < 1 ||
      tm.tm_mday > 31 || tm.tm_hour < 0 || tm.tm_hour > 23 || tm.tm_min < 0 || tm.tm_min > 59 ||
      tm.tm_sec < 0 || tm.tm_sec > 60)
    throw DeviceError("xsd:dateTime out of range: '" + text.substr(0, 40) + "'");
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  auto t = std::chrono::system_clock::from_time_t(timegm(&tm));
  std::size_t i = static_cast<std::size_t>(consumed);
  if (i < text.size() && text[i] == '.') {
    double frac = 0, scale = 0.1;
    for (++i; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i) {
      frac += scale * (text[i] - '0');
      scale /= 10;
    }
    t += std::chrono::duration_cast<std::chrono::system_clock::duration>(
        std::chrono::duration<double>(frac));
  }
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
    int hh = 0, mm = 0;
    if (std::sscanf(text.c_str() + i + 1, "%2d:%2d", &hh, &mm) != 2 || hh < 0 || hh > 23 ||
        mm < 0 || mm > 59)
      throw DeviceError("bad time zone in xsd:dateTime '" + text + "'");
    const auto offset = std::chrono::hours(hh) + std::chrono::minutes(mm);
    t += text[i] == '+' ? -offset : offset;
  } else if (i < text.size() && text[i] != 'Z') {
    throw DeviceError("trailing text in xsd:dateTime '" + text + "'");
  }
  return t;
}

std::string hex_digest(const std::string& algorithm, const std::string& data) {
  const char* name = algorithm == "SHA-256" || algorithm == "SHA-256-sess" ? "SHA256"
                     : algorithm == "MD5" || algorithm == "MD5-sess"       ? "MD5"
                                                                           : nullptr;
  if (name == nullptr) throw DeviceError("unsupported HTTP digest algorithm '" + algorithm + "'");
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (std::uint8_t b : digest_bytes(name, bytes_of(data))) {
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

namespace {
// key=value or key="quoted, value" pairs separated by commas.
std::map<std::string, std::string> parse_params(const std::string& s) {
  std::map<std::string, std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == ','))
      ++i;
    std::size_t k = i;
    while (i < s.size() && s[i] != '=' && s[i] != ',')
      ++i;
    std::string key = s.substr(k, i - k);
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back())))
      key.pop_back();
    if (i >= s.size() || s[i] != '=') {
      if (!key.empty()) out[key] = "";
      continue;
    }
    ++i;
    std::string value;
    if (i < s.size() && s[i] == '"') {
      for (++i; i < s.size() && s[i] != '"'; ++i) {
        if (s[i] == '\\' && i + 1 < s.size()) ++i;
        value += s[i];
      }
      if (i >= s.size()) throw DeviceError("unterminated quoted string in a Digest header");
      ++i;
    } else {
      while (i < s.size() && s[i] != ',')
        value += s[i++];
      while (!value.empty() && std::isspace(static_cast<unsigned char>(value.back())))
        value.pop_back();
    }
    for (auto& c : key)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out[key] = value;
  }
  return out;
}
std::string strip_scheme(const std::string& header) {
  std::size_t i = 0;
  while (i < header.size() && std::isspace(static_cast<unsigned char>(header[i])))
    ++i;
  if (header.compare(i, 6, "Digest") != 0 && header.compare(i, 6, "digest") != 0)
    throw DeviceError("not a Digest header: '" + header.substr(0, 40) + "'");
  return header.substr(i + 6);
}
}  // namespace

DigestChallenge parse_digest_challenge(const std::string& header) {
  auto p = parse_params(strip_scheme(header));
  DigestChallenge c;
  c.realm = p["realm"];
  c.nonce = p["nonce"];
  c.opaque = p["opaque"];
  if (!p["algorithm"].empty()) c.algorithm = p["algorithm"];
  c.stale = p["stale"] == "true" || p["stale"] == "TRUE";
  // qop may list several ("auth,auth-int"): choose auth.
  const std::string qop = p["qop"];
  if (!qop.empty()) {
    std::stringstream ss(qop);
    std::string item;
    while (std::getline(ss, item, ',')) {
      while (!item.empty() && item.front() == ' ')
        item.erase(item.begin());
      if (item == "auth") c.qop = "auth";
    }
    if (c.qop.empty()) throw DeviceError("the device offers only qop=" + qop + " (need auth)");
  }
  if (c.nonce.empty()) throw DeviceError("a Digest challenge without a nonce");
  return c;
}

std::map<std::string, std::string> parse_digest_authorization(const std::string& header) {
  return parse_params(strip_scheme(header));
}

std::string http_digest_response(const std::string& algorithm, const std::string& user,
                                 const std::string& realm, const std::string& password,
                                 const std::string& method, const std::string& uri,
                                 const std::string& nonce, const std::string& nc,
                                 const std::string& cnonce, const std::string& qop) {
  const std::string ha1 = hex_digest(algorithm, user + ":" + realm + ":" + password);
  const std::string ha2 = hex_digest(algorithm, method + ":" + uri);
  if (qop.empty()) return hex_digest(algorithm, ha1 + ":" + nonce + ":" + ha2);
  return hex_digest(algorithm, ha1 + ":" + nonce + ":" + nc + ":" + cnonce + ":" + qop + ":" + ha2);
}

std::string read_password_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw DeviceError("cannot read the password file " + path);
  if (!S_ISREG(st.st_mode)) throw DeviceError("the password file " + path + " is not a file");
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0)
    throw DeviceError("the password file " + path +
                      " can be read or written by others than its owner (chmod 600 it)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DeviceError("cannot read the password file " + path);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!s.empty() && s.back() == '\n') s.pop_back();
  if (!s.empty() && s.back() == '\r') s.pop_back();
  return s;
}

Credentials load_credentials(const std::string& user, const std::string& password_file) {
  Credentials c;
  c.user = user;
  if (c.user.empty())
    if (const char* u = std::getenv("REACH_ONVIF_USER")) c.user = u;
  std::string file = password_file;
  if (file.empty())
    if (const char* f = std::getenv("REACH_ONVIF_PASSWORD_FILE")) file = f;
  if (!file.empty()) {
    c.password = read_password_file(file);
  } else if (const char* p = std::getenv("REACH_ONVIF_PASSWORD")) {
    c.password = p;
  }
  return c;
}

}  // namespace reach::surveillance::onvif

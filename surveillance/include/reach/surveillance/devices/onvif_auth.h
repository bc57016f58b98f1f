// SPDX-License-Identifier: Apache-2.0
// Authentication for ONVIF devices.
//
// WS-Security UsernameToken (OASIS UsernameToken Profile 1.0; ONVIF Core 5.9.5):
//   PasswordDigest = Base64(SHA-1(Base64Decode(Nonce) || Created || Password))
// with Created the xsd:dateTime text exactly as sent, in the device's clock.
// HTTP Digest (RFC 2617, RFC 7616), qop=auth or none, MD5 or SHA-256:
//   HA1 = H(user:realm:password), HA2 = H(METHOD:uri),
//   response = H(HA1:nonce:nc:cnonce:qop:HA2)  (or H(HA1:nonce:HA2) without qop).
// Credentials come from the environment or from a file only its owner can read; they are never
// in a spec and never logged.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>
#include "reach/surveillance/devices/device_error.h"

namespace reach::surveillance::onvif {

std::string base64_encode(std::span<const std::uint8_t> bytes);
/// Throws DeviceError on malformed input.
std::vector<std::uint8_t> base64_decode(const std::string& text);
std::vector<std::uint8_t> random_bytes(std::size_t n);

std::string password_digest(const std::string& nonce_base64, const std::string& created,
                            const std::string& password);

/// xsd:dateTime in UTC: "2014-12-24T19:14:37.017Z" (with milliseconds) or "...:37Z".
std::string xsd_datetime(std::chrono::system_clock::time_point t, bool milliseconds = true);
/// Parses "YYYY-MM-DDThh:mm:ss[.fff](Z|+hh:mm)"; throws DeviceError.
std::chrono::system_clock::time_point parse_xsd_datetime(const std::string& text);

std::string hex_digest(const std::string& algorithm, const std::string& data);  // MD5, SHA-256

struct DigestChallenge {
  std::string realm, nonce, opaque, algorithm = "MD5";
  std::string qop;  ///< the chosen qop ("auth" or empty)
  bool stale = false;
};
/// Parses one `WWW-Authenticate: Digest ...` value (quoted strings, commas); throws DeviceError.
DigestChallenge parse_digest_challenge(const std::string& header);
/// The parameters of an `Authorization: Digest ...` header, by name (quotes removed).
std::map<std::string, std::string> parse_digest_authorization(const std::string& header);

std::string http_digest_response(const std::string& algorithm, const std::string& user,
                                 const std::string& realm, const std::string& password,
                                 const std::string& method, const std::string& uri,
                                 const std::string& nonce, const std::string& nc,
                                 const std::string& cnonce, const std::string& qop);

struct Credentials {
  std::string user, password;
  bool empty() const { return user.empty(); }
};
/// Credentials for a device: user from REACH_ONVIF_USER (or `user` if given), password from the
/// file `password_file` (or $REACH_ONVIF_PASSWORD_FILE), else $REACH_ONVIF_PASSWORD. A password
/// file must be a regular file that only its owner can read or write (mode 0600 or 0400):
/// anything else is refused with a DeviceError saying so. One trailing newline is dropped.
Credentials load_credentials(const std::string& user = "", const std::string& password_file = "");
/// Reads a password file under the rule above.
std::string read_password_file(const std::string& path);

}  // namespace reach::surveillance::onvif

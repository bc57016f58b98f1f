// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/onvif_client.h"
#include "reach/surveillance/devices/device_error.h"

#include <curl/curl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

namespace reach::surveillance::onvif {

namespace {

void global_init() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

std::size_t collect(char* data, std::size_t size, std::size_t n, void* out) {
  static_cast<std::string*>(out)->append(data, size * n);
  return size * n;
}

std::string path_of(const std::string& xaddr) {
  // http://host[:port]/path -> /path
  const auto scheme = xaddr.find("://");
  const auto start = scheme == std::string::npos ? 0 : scheme + 3;
  const auto slash = xaddr.find('/', start);
  return slash == std::string::npos ? "/" : xaddr.substr(slash);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

XmlElement vector_element(const char* name, double x, std::optional<double> y = std::nullopt) {
  // The last check before the wire: "nan" in a SOAP body made the simulator's head run at full
  // speed (issue 28).
  if (!std::isfinite(x) || (y && !std::isfinite(*y)))
    throw DeviceError(std::string("ONVIF: refused to send a non-finite ") + name);
  XmlElement e{.name = name, .ns = kSchemaNs};
  e.attributes.emplace_back("x", number(x));
  if (y) e.attributes.emplace_back("y", number(*y));
  return e;
}

XmlElement profile_request(const char* op, const std::string& profile) {
  XmlElement e{.name = op, .ns = kPtzNs};
  e.add({.name = "ProfileToken", .text = profile});
  return e;
}

}  // namespace

Client::Client(ClientOptions options) : options_(std::move(options)) {
  global_init();
  curl_ = curl_easy_init();
  if (curl_ == nullptr) throw DeviceError("ONVIF: cannot initialise libcurl");
  ptz_path_ = options_.device_path;
}

Client::~Client() {
  if (curl_) curl_easy_cleanup(static_cast<CURL*>(curl_));
}

void Client::set_ptz_address(const std::string& xaddr) {
  if (!xaddr.empty()) ptz_path_ = path_of(xaddr);
}

XmlDocument Client::call(const std::string& path, const char* service_ns, const std::string& op,
                         const XmlElement& body, bool authenticate) {
  std::optional<UsernameToken> token;
  const auto& cred = options_.credentials;
  if (authenticate && !cred.empty()) {
    const auto device_now = std::chrono::system_clock::now() +
                            std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                std::chrono::duration<double>(clock_offset_));
    UsernameToken t;
    t.user = cred.user;
    t.nonce = base64_encode(random_bytes(16));
    t.created = xsd_datetime(device_now);
    t.password_digest = password_digest(t.nonce, t.created, cred.password);
    token = t;
  }
  const std::string request = soap_envelope(body, token);
  const std::string url = "http://" + options_.host + ":" + std::to_string(options_.port) + path;
  CURL* c = static_cast<CURL*>(curl_);
  curl_easy_reset(c);
  std::string response;
  curl_slist* headers = nullptr;
  const std::string content_type =
      std::string("Content-Type: application/soap+xml; charset=utf-8; action=\"") + service_ns +
      "/" + op + "\"";
  headers = curl_slist_append(headers, content_type.c_str());
  curl_easy_setopt(c, CURLOPT_URL, url.c_str());
  curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers);
  curl_easy_setopt(c, CURLOPT_POSTFIELDS, request.c_str());
  curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE, static_cast<long>(request.size()));
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, collect);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &response);
  curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, static_cast<long>(options_.timeout.count()));
  curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(options_.timeout.count()));
  curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(c, CURLOPT_PROTOCOLS_STR, "http,https");
  const std::string where =
      "ONVIF " + op + " (" + options_.host + ":" + std::to_string(options_.port) + path + ")";
  // HTTP Digest only once the device has asked for it (a 401 with a Digest challenge): libcurl
  // then answers the challenge, choosing SHA-256 or MD5 as offered. (With Digest enabled up
  // front, libcurl probes with an empty POST, which devices without HTTP auth reject.)
  CURLcode rc = CURLE_OK;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool digest = http_digest_ && authenticate && !cred.empty();
    if (digest) {
      curl_easy_setopt(c, CURLOPT_HTTPAUTH, CURLAUTH_DIGEST);
      curl_easy_setopt(c, CURLOPT_USERNAME, cred.user.c_str());
      curl_easy_setopt(c, CURLOPT_PASSWORD, cred.password.c_str());
    }
    response.clear();
    rc = curl_easy_perform(c);
    if (rc != CURLE_OK) break;
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &last_status_);
    if (last_status_ != 401 || digest || !authenticate || cred.empty()) break;
    struct curl_header* h = nullptr;
    if (curl_easy_header(c, "WWW-Authenticate", 0, CURLH_HEADER, -1, &h) != CURLHE_OK) break;
    if (std::string(h->value).rfind("Digest", 0) != 0) break;
    http_digest_ = true;
  }
  curl_slist_free_all(headers);
  if (rc != CURLE_OK) throw DeviceError(where + ": " + curl_easy_strerror(rc));
  std::optional<XmlDocument> doc;
  try {
    doc.emplace(XmlDocument::parse(response, "the reply"));
  } catch (const DeviceError& e) {
    throw DeviceError(where + ": HTTP " + std::to_string(last_status_) + ", " + e.what());
  }
  if (auto fault = parse_fault(*doc)) {
    std::string msg = where + ": the device answered with a fault";
    if (!fault->subcode.empty()) msg += " " + fault->subcode;
    if (!fault->reason.empty()) msg += " (" + fault->reason + ")";
    throw DeviceError(msg + ", HTTP " + std::to_string(last_status_));
  }
  if (last_status_ >= 400) throw DeviceError(where + ": HTTP " + std::to_string(last_status_));
  return std::move(*doc);
}

std::chrono::system_clock::time_point Client::get_system_date_and_time() {
  auto doc = call(options_.device_path, kDeviceNs, "GetSystemDateAndTime",
                  {.name = "GetSystemDateAndTime", .ns = kDeviceNs}, false);
  const auto device = parse_system_date_and_time(doc);
  clock_offset_ = std::chrono::duration<double>(device - std::chrono::system_clock::now()).count();
  return device;
}

std::vector<ServiceAddress> Client::get_services() {
  XmlElement body{.name = "GetServices", .ns = kDeviceNs};
  body.add({.name = "IncludeCapability", .text = "false"});
  return parse_services(call(options_.device_path, kDeviceNs, "GetServices", body, true));
}

std::string Client::get_capabilities_ptz() {
  XmlElement body{.name = "GetCapabilities", .ns = kDeviceNs};
  body.add({.name = "Category", .text = "All"});
  return parse_capabilities_ptz(
      call(options_.device_path, kDeviceNs, "GetCapabilities", body, true));
}

std::vector<Profile> Client::get_profiles() {
  return parse_profiles(call(options_.device_path, kMediaNs, "GetProfiles",
                             {.name = "GetProfiles", .ns = kMediaNs}, true));
}

std::vector<PtzNode> Client::get_nodes() {
  return parse_nodes(call(ptz_path_, kPtzNs, "GetNodes", {.name = "GetNodes", .ns = kPtzNs}, true));
}

std::vector<PtzConfiguration> Client::get_configurations() {
  return parse_configurations(call(ptz_path_, kPtzNs, "GetConfigurations",
                                   {.name = "GetConfigurations", .ns = kPtzNs}, true));
}

void Client::absolute_move(const std::string& profile, double pan, double tilt, double zoom,
                           std::optional<std::array<double, 3>> speed) {
  XmlElement body = profile_request("AbsoluteMove", profile);
  XmlElement& pos = body.add({.name = "Position"});
  pos.add(vector_element("PanTilt", pan, tilt));
  pos.add(vector_element("Zoom", zoom));
  if (speed) {
    XmlElement& s = body.add({.name = "Speed"});
    s.add(vector_element("PanTilt", (*speed)[0], (*speed)[1]));
    s.add(vector_element("Zoom", (*speed)[2]));
  }
  call(ptz_path_, kPtzNs, "AbsoluteMove", body, true);
}

void Client::relative_move(const std::string& profile, double pan, double tilt, double zoom) {
  XmlElement body = profile_request("RelativeMove", profile);
  XmlElement& t = body.add({.name = "Translation"});
  t.add(vector_element("PanTilt", pan, tilt));
  t.add(vector_element("Zoom", zoom));
  call(ptz_path_, kPtzNs, "RelativeMove", body, true);
}

void Client::continuous_move(const std::string& profile, double pan, double tilt, double zoom,
                             std::optional<double> timeout_s) {
  XmlElement body = profile_request("ContinuousMove", profile);
  XmlElement& v = body.add({.name = "Velocity"});
  v.add(vector_element("PanTilt", pan, tilt));
  v.add(vector_element("Zoom", zoom));
  if (timeout_s) body.add({.name = "Timeout", .text = "PT" + number(*timeout_s) + "S"});
  call(ptz_path_, kPtzNs, "ContinuousMove", body, true);
}

void Client::stop(const std::string& profile) {
  XmlElement body = profile_request("Stop", profile);
  body.add({.name = "PanTilt", .text = "true"});
  body.add({.name = "Zoom", .text = "true"});
  call(ptz_path_, kPtzNs, "Stop", body, true);
}

PtzStatus Client::get_status(const std::string& profile) {
  return parse_status(
      call(ptz_path_, kPtzNs, "GetStatus", profile_request("GetStatus", profile), true));
}

// ---- the device ----

PtzCalibration DeviceOptions::default_calibration() {
  PtzCalibration c;
  // Full speeds: the simulator's (0.5 generic units/s at speed 1), i.e. pi/2 and pi/4 rad/s;
  // a real camera's must be measured (docs/hardware.md).
  c.pan = {0, 1, 1 / M_PI, M_PI / 2};
  c.tilt = {0, -1, 2 / M_PI, M_PI / 4};  // ONVIF y grows upwards; the model's tilt downwards
  c.zoom = {-1, 1, 1, 0.5};              // zoom factor 1 at generic 0
  return c;
}

OnvifPtzDevice::OnvifPtzDevice(DeviceOptions options) : options_(std::move(options)) {}

OnvifPtzDevice::~OnvifPtzDevice() {
  try {
    close();
  } catch (...) {  // destructors do not throw; close() already tried to stop the camera
  }
}

std::string OnvifPtzDevice::name() const {
  // Never the credentials.
  return "onvif://" + options_.client.host + ":" + std::to_string(options_.client.port);
}

Client& OnvifPtzDevice::client() {
  if (!client_) throw DeviceError(name() + ": the device is not open");
  return *client_;
}

void OnvifPtzDevice::open() {
  auto c = std::make_unique<Client>(options_.client);
  c->get_system_date_and_time();
  c->set_ptz_address(c->get_capabilities_ptz());
  auto profiles = c->get_profiles();
  auto with_ptz = std::find_if(profiles.begin(), profiles.end(),
                               [](const Profile& p) { return !p.ptz_configuration_token.empty(); });
  if (with_ptz == profiles.end())
    throw DeviceError(name() + ": no media profile has a PTZ configuration");
  profile_ = with_ptz->token;
  auto nodes = c->get_nodes();
  if (nodes.empty()) throw DeviceError(name() + ": GetNodes lists no PTZ node");
  node_ = nodes.front();
  if (!node_.absolute_pan_tilt)
    throw DeviceError(name() + ": the PTZ node has no absolute pan/tilt space (AbsoluteMove)");
  // Intersect the model's limits with what the node's absolute space allows.
  const auto& cal = options_.calibration;
  auto limit = [&](PtzAxis a, const Range& r) {
    const auto i = static_cast<std::size_t>(a);
    const double m1 = cal.axis(a).to_model(r.min), m2 = cal.axis(a).to_model(r.max);
    options_.capabilities.min[i] = std::max(options_.capabilities.min[i], std::min(m1, m2));
    options_.capabilities.max[i] = std::min(options_.capabilities.max[i], std::max(m1, m2));
  };
  limit(PtzAxis::Pan, node_.absolute_pan_tilt->x);
  limit(PtzAxis::Tilt, node_.absolute_pan_tilt->y);
  if (node_.absolute_zoom) limit(PtzAxis::Zoom, node_.absolute_zoom->x);
  client_ = std::move(c);
}

void OnvifPtzDevice::release() {
  client_.reset();  // no Stop: the camera goes on with what it was doing
}

void OnvifPtzDevice::close() {
  if (!client_) return;
  try {
    client_->stop(profile_);
  } catch (const DeviceError&) {  // the camera is gone: nothing more to tell it
  }
  client_.reset();
}

PtzState OnvifPtzDevice::read_state() {
  const PtzStatus s = client().get_status(profile_);
  const auto& cal = options_.calibration;
  PtzState out;
  out.pan = cal.pan.to_model(s.pan);
  out.tilt = cal.tilt.to_model(s.tilt);
  out.zoom = cal.zoom.to_model(s.zoom);
  out.moving = s.pan_tilt_move == "MOVING" || s.zoom_move == "MOVING";
  out.time =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  return out;
}

void OnvifPtzDevice::move_to(double pan, double tilt, double zoom, double speed) {
  const auto& cal = options_.calibration;
  const auto& caps = options_.capabilities;
  // The speed space is a fraction of each axis' full speed (its calibration's, in rad/s): not of
  // our limit, which sent the camera's own maximum (issue 28).
  std::optional<std::array<double, 3>> generic_speed;
  if (speed > 0) {
    const AxisCalibration* axes[3] = {&cal.pan, &cal.tilt, &cal.zoom};
    generic_speed.emplace();
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(axes[i]->full_speed > 0))
        throw DeviceError(name() + ": a speed-limited move needs the calibration's full_speed");
      (*generic_speed)[i] = std::min(1.0, speed / axes[i]->full_speed);
    }
  }
  const double v[3] = {pan, tilt, zoom};
  for (std::size_t i = 0; i < 3; ++i)
    if (!(v[i] >= caps.min[i] && v[i] <= caps.max[i]))
      throw DeviceError(name() + ": refused a move outside the device's range (axis " +
                        std::to_string(i) + ": " + std::to_string(v[i]) + ")");
  client().absolute_move(profile_, cal.pan.to_device(pan), cal.tilt.to_device(tilt),
                         cal.zoom.to_device(zoom), generic_speed);
}

void OnvifPtzDevice::set_velocity(double pan_rate, double tilt_rate, double zoom_rate) {
  const auto& caps = options_.capabilities;
  const auto& cal = options_.calibration;
  (void)caps;
  auto generic = [&](double rate, const AxisCalibration& a) {
    if (rate == 0) return 0.0;
    if (!(a.full_speed > 0))
      throw DeviceError(name() + ": a velocity move needs the calibration's full_speed");
    return std::clamp(a.sign * rate / a.full_speed, -1.0, 1.0);
  };
  client().continuous_move(profile_, generic(pan_rate, cal.pan), generic(tilt_rate, cal.tilt),
                           generic(zoom_rate, cal.zoom), options_.velocity_timeout_s);
}

void OnvifPtzDevice::stop() {
  client().stop(profile_);
}

}  // namespace reach::surveillance::onvif

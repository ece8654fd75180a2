#include "api/image_reader.hpp"

#include <string_view>

#include "api/base64.hpp"

namespace swatchd::api::upload {
namespace {

bool is_png(std::string_view b) {
  return b.size() >= 4 && b.substr(0, 4) == std::string_view("\x89PNG", 4);
}
bool is_jpeg(std::string_view b) {
  return b.size() >= 3 && b.substr(0, 3) == std::string_view("\xFF\xD8\xFF", 3);
}
// A RIFF container of form type WEBP (EXT_texture_webp).
bool is_webp(std::string_view b) {
  return b.size() >= 12 && b.substr(0, 4) == "RIFF" && b.substr(8, 4) == "WEBP";
}

// The image's bufferView: buffer index, offset and length, inside the buffer.
Err read_image_view(const json& bv, const std::string& p, const json* views,
                    const std::vector<BufferInfo>& buf, ImageInfo& img) {
  img.via_buffer_view = true;
  SWATCHD_TRY(as_index(bv, at(p, "bufferView"), "bufferView", count_of(views), "bufferView",
                       img.buffer_view));
  const std::string vp = at("/bufferViews", static_cast<std::size_t>(img.buffer_view));
  const json& view = (*views)[static_cast<std::size_t>(img.buffer_view)];
  const json* vb = member(view, "buffer");
  if (vb == nullptr) return invalid(at(vp, "buffer"), "bufferView.buffer is required");
  SWATCHD_TRY(as_index(*vb, at(vp, "buffer"), "buffer", buf.size(), "buffer", img.buffer));
  if (const json* off = member(view, "byteOffset")) {
    SWATCHD_TRY(as_uint(*off, at(vp, "byteOffset"), "byteOffset", UINT64_MAX, img.offset));
  }
  const json* len = member(view, "byteLength");
  if (len == nullptr) return invalid(at(vp, "byteLength"), "bufferView.byteLength is required");
  SWATCHD_TRY(as_uint(*len, at(vp, "byteLength"), "byteLength", UINT64_MAX, img.length));
  if (img.length < 1) return invalid(at(vp, "byteLength"), "byteLength = 0 is below the minimum 1");
  const std::uint64_t buffer_length = buf[static_cast<std::size_t>(img.buffer)].byte_length;
  const std::string in_buffer = " buffer " + std::to_string(img.buffer) + " (byteLength " +
                                std::to_string(buffer_length) + ")";
  // Overflow-free: offset <= buffer_length first, then length <= what remains.
  if (img.offset >= buffer_length) {
    return invalid(at(vp, "byteOffset"),
                   "byteOffset = " + std::to_string(img.offset) + " is not inside" + in_buffer);
  }
  if (img.length > buffer_length - img.offset) {
    return invalid(at(vp, "byteLength"), "byteOffset " + std::to_string(img.offset) +
                                             " + byteLength " + std::to_string(img.length) +
                                             " runs past the end of" + in_buffer);
  }
  return std::nullopt;
}

Err read_image(const json& im, std::size_t i, const json* views, const std::vector<BufferInfo>& buf,
               ImageInfo& img) {
  const std::string p = at("/images", i);
  const json* uri = member(im, "uri");
  const json* bv = member(im, "bufferView");
  if ((uri != nullptr) == (bv != nullptr)) {
    return invalid(p, "an image needs exactly one of uri and bufferView");
  }
  if (const json* mime = member(im, "mimeType")) {
    if (!mime->is_string())
      return invalid(at(p, "mimeType"), "mimeType = " + show(*mime) + " is not a string");
    img.mime = mime->get<std::string>();
  }
  if (bv != nullptr) return read_image_view(*bv, p, views, buf, img);
  if (!uri->is_string()) return invalid(at(p, "uri"), "uri = " + show(*uri) + " is not a string");
  img.uri = uri->get<std::string>();
  return check_uri(img.uri, at(p, "uri"), true, img.uri_info);
}

// The encoded bytes of image i into src (then available); left unavailable when its part is not
// uploaded (warned here) or its buffer is unavailable (warned by resolve_buffer_bytes).
Err fetch_image_bytes(const Upload& upload, std::size_t i, const ImageInfo& info,
                      const std::vector<BufferInfo>& buf,
                      const std::vector<gltf_detail::TinyImage>& loaded, ImageSource& src,
                      Warnings& warnings) {
  if (info.via_buffer_view) {
    if (!buf[static_cast<std::size_t>(info.buffer)].available) return std::nullopt;
    const auto& t = loaded[i];
    if (!t.from_buffer_view || t.bytes.size() != info.length) {
      return make_error(ErrorCode::Internal,
                        "image " + std::to_string(i) + " bytes were not loaded");
    }
    src.bytes = t.bytes;
  } else if (info.uri_info.is_data) {
    auto decoded = base64_decode(std::string_view(info.uri).substr(info.uri_info.payload_offset));
    if (!decoded) return invalid(at(src.pointer, "uri"), "the data: uri holds invalid base64");
    if (decoded->empty()) return invalid(at(src.pointer, "uri"), "the data: uri holds no bytes");
    src.bytes = std::move(*decoded);
    if (src.mime_type.empty()) src.mime_type = info.uri_info.mime;
  } else if (const std::string* res = find_resource(upload, info.uri_info)) {
    src.bytes = *res;
  } else {
    warnings.push_back(Warning{"image_missing",
                               "image " + std::to_string(i) + " (\"" + show_uri(info.uri) +
                                   "\") is not in the upload; materials sampling it cannot use it",
                               at(src.pointer, "uri")});
    return std::nullopt;
  }
  src.available = true;
  return std::nullopt;
}

// T7: only PNG, JPEG and WebP (by magic bytes, whatever mimeType says) go on to a decoder.
void check_magic(std::size_t i, ImageSource& src, Warnings& warnings) {
  const bool png = is_png(src.bytes), jpeg = is_jpeg(src.bytes), webp = is_webp(src.bytes);
  if (!png && !jpeg && !webp) {
    warnings.push_back(Warning{"image_format_unsupported",
                               "image " + std::to_string(i) +
                                   " is not PNG, JPEG or WebP (by its magic bytes); it will not "
                                   "be sampled",
                               src.pointer});
    src.bytes.clear();
    src.available = false;
    return;
  }
  const char* actual = png ? "image/png" : jpeg ? "image/jpeg" : "image/webp";
  const bool known = src.mime_type == "image/png" || src.mime_type == "image/jpeg" ||
                     src.mime_type == "image/webp";
  if (known && src.mime_type != actual) {
    warnings.push_back(Warning{"image_mime_mismatch",
                               "image " + std::to_string(i) + " is declared " +
                                   gltf_detail::sanitize_text(src.mime_type, 32) +
                                   " but its bytes are " +
                                   (png    ? "PNG"
                                    : jpeg ? "JPEG"
                                           : "WebP"),
                               src.pointer});
  }
}

}  // namespace

Err read_images(const json* images, const json* views, std::vector<BufferInfo>& buf,
                std::vector<ImageInfo>& out) {
  out.assign(count_of(images), ImageInfo{});
  for (std::size_t i = 0; i < out.size(); ++i) {
    SWATCHD_TRY(read_image((*images)[i], i, views, buf, out[i]));
    if (out[i].via_buffer_view) buf[static_cast<std::size_t>(out[i].buffer)].needed = true;
  }
  return std::nullopt;
}

Err image_sources(const Upload& upload, const std::vector<ImageInfo>& img,
                  const std::vector<BufferInfo>& buf,
                  const std::vector<gltf_detail::TinyImage>& loaded, std::vector<ImageSource>& out,
                  Warnings& warnings) {
  out.resize(img.size());
  for (std::size_t i = 0; i < img.size(); ++i) {
    ImageSource& src = out[i];
    src.pointer = at("/images", i);
    src.mime_type = img[i].mime;
    SWATCHD_TRY(fetch_image_bytes(upload, i, img[i], buf, loaded, src, warnings));
    if (src.available) check_magic(i, src, warnings);
  }
  return std::nullopt;
}

}  // namespace swatchd::api::upload

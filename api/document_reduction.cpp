#include "api/document_reduction.hpp"

#include <string>

namespace swatchd::api::upload {

ReducedDocument reduce_document(const TopLevel& top, const std::vector<ImageInfo>& img,
                                const std::vector<BufferInfo>& buf) {
  ReducedDocument out;
  json& reduced = out.document;
  reduced = json::object();
  reduced["asset"] = *top.asset;
  if (top.used) reduced["extensionsUsed"] = *top.used;
  if (top.required) reduced["extensionsRequired"] = *top.required;
  if (top.materials) reduced["materials"] = *top.materials;
  if (top.textures) reduced["textures"] = *top.textures;
  if (top.samplers) reduced["samplers"] = *top.samplers;
  std::vector<int> new_buffer(buf.size(), -1);
  json rbuffers = json::array(), rviews = json::array(), rimages = json::array();
  for (std::size_t i = 0; i < img.size(); ++i) {
    json im = (*top.images)[i];
    im.erase("uri");
    im.erase("bufferView");
    const ImageInfo& info = img[i];
    if (info.via_buffer_view && buf[static_cast<std::size_t>(info.buffer)].available) {
      int& nb = new_buffer[static_cast<std::size_t>(info.buffer)];
      if (nb < 0) {
        nb = static_cast<int>(out.buffers.size());
        const BufferInfo& b = buf[static_cast<std::size_t>(info.buffer)];
        out.buffers.push_back(b.bytes);
        rbuffers.push_back({{"byteLength", b.byte_length},
                            {"uri", gltf_detail::buffer_key(out.buffers.size() - 1)}});
      }
      rviews.push_back({{"buffer", nb}, {"byteOffset", info.offset}, {"byteLength", info.length}});
      im["bufferView"] = rviews.size() - 1;
    } else {
      im["uri"] =
          "swatchd-image-" + std::to_string(i);  // never loaded (TINYGLTF_NO_EXTERNAL_IMAGE)
    }
    rimages.push_back(std::move(im));
  }
  if (!rbuffers.empty()) reduced["buffers"] = std::move(rbuffers);
  if (!rviews.empty()) reduced["bufferViews"] = std::move(rviews);
  if (!rimages.empty()) reduced["images"] = std::move(rimages);
  return out;
}

Expected<std::vector<gltf_detail::TinyImage>> cross_check_with_tinygltf(
    const ReducedDocument& reduced, std::size_t materials, std::size_t textures,
    std::size_t images) {
  auto tiny = gltf_detail::run_tinygltf(reduced.document.dump(), reduced.buffers);
  if (!tiny.ok) return invalid("", "the glTF parser rejected the document: " + tiny.error);
  if (tiny.materials != materials || tiny.textures != textures || tiny.images.size() != images) {
    return make_error(ErrorCode::Internal,
                      "the glTF parser and the validator disagree on the document");
  }
  return std::move(tiny.images);
}

}  // namespace swatchd::api::upload

#include "app/review/tile_cache.h"

#include <opencv2/imgcodecs.hpp>

namespace flue::review {

Texture UploadTexture(GuiRenderer& renderer, const cv::Mat& bgr) {
  return {renderer.CreateTexture(bgr), bgr.cols, bgr.rows};
}

void ReleaseTexture(GuiRenderer* renderer, Texture& texture) {
  if (renderer != nullptr && texture.id != 0) renderer->DeleteTexture(texture.id);
  texture.id = 0;
}

void TileCache::Clear() {
  for (auto& [path, entry] : entries_) ReleaseTexture(renderer_, entry.first);
  entries_.clear();
  order_.clear();
}

const Texture* TileCache::Get(const std::string& path, bool may_load) {
  if (const auto it = entries_.find(path); it != entries_.end()) {
    order_.splice(order_.begin(), order_, it->second.second);
    return &it->second.first;
  }
  if (!may_load || missing_.contains(path)) return nullptr;
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  ++loads_;
  if (image.empty()) {
    missing_.insert(path);
    return nullptr;
  }
  order_.push_front(path);
  auto& entry = entries_[path];
  entry = {UploadTexture(*renderer_, image), order_.begin()};
  while (entries_.size() > capacity_) {
    auto victim = entries_.find(order_.back());
    ReleaseTexture(renderer_, victim->second.first);
    entries_.erase(victim);
    order_.pop_back();
  }
  return &entry.first;
}

}  // namespace flue::review

#include "io/colmap_database.h"

#include <algorithm>
#include <cstring>

#include <sqlite3.h>

#include "io/error.h"
#include "io/sqlite_statement.h"

namespace flue::io {
namespace {

class Statement : public SqliteStatement {
 public:
  Statement(sqlite3* db, const std::string& path, const char* sql)
      : SqliteStatement(db, path, sql, "a COLMAP database") {}
};

}  // namespace

ColmapDatabase::ColmapDatabase(const std::string& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw IoError(path + ": cannot open the COLMAP database: " + message);
  }
  sqlite3_busy_timeout(db_, 5000);
  Statement check(db_, path_, "SELECT image_id, name, camera_id FROM images LIMIT 1");
}

ColmapDatabase::~ColmapDatabase() { sqlite3_close(db_); }

std::vector<ColmapDatabaseImage> ColmapDatabase::Images() const {
  Statement s(db_, path_,
              "SELECT images.image_id, images.name, images.camera_id, "
              "COALESCE(keypoints.rows, 0) FROM images LEFT JOIN keypoints "
              "ON images.image_id = keypoints.image_id ORDER BY images.image_id");
  std::vector<ColmapDatabaseImage> out;
  while (s.Step()) {
    ColmapDatabaseImage image;
    image.id = sqlite3_column_int64(s.get(), 0);
    const unsigned char* name = sqlite3_column_text(s.get(), 1);
    image.name = name != nullptr ? reinterpret_cast<const char*>(name) : "";
    image.camera_id = sqlite3_column_int64(s.get(), 2);
    image.keypoints = sqlite3_column_int64(s.get(), 3);
    out.push_back(std::move(image));
  }
  return out;
}

std::vector<ColmapDatabaseCamera> ColmapDatabase::Cameras() const {
  Statement s(db_, path_,
              "SELECT camera_id, model, width, height, params FROM cameras ORDER BY camera_id");
  std::vector<ColmapDatabaseCamera> out;
  while (s.Step()) {
    ColmapDatabaseCamera c;
    c.id = sqlite3_column_int64(s.get(), 0);
    c.camera.model_id = sqlite3_column_int(s.get(), 1);
    c.camera.model = ColmapModelName(c.camera.model_id);
    c.camera.width = sqlite3_column_int(s.get(), 2);
    c.camera.height = sqlite3_column_int(s.get(), 3);
    const int bytes = sqlite3_column_bytes(s.get(), 4);
    c.camera.params.resize(static_cast<std::size_t>(bytes) / sizeof(double));
    if (bytes > 0)
      std::memcpy(c.camera.params.data(), sqlite3_column_blob(s.get(), 4),
                  c.camera.params.size() * sizeof(double));
    out.push_back(std::move(c));
  }
  return out;
}

void ColmapDatabase::SetCamera(std::int64_t camera_id, const Camera& camera) {
  const ColmapCamera c = ToColmapCamera(camera);
  Statement s(db_, path_,
              "UPDATE cameras SET model = ?, width = ?, height = ?, params = ?, "
              "prior_focal_length = 1 WHERE camera_id = ?");
  sqlite3_bind_int(s.get(), 1, c.model_id);
  sqlite3_bind_int(s.get(), 2, c.width);
  sqlite3_bind_int(s.get(), 3, c.height);
  sqlite3_bind_blob(s.get(), 4, c.params.data(), static_cast<int>(c.params.size() * sizeof(double)),
                    SQLITE_TRANSIENT);
  sqlite3_bind_int64(s.get(), 5, camera_id);
  s.Step();
  if (sqlite3_changes(db_) != 1)
    throw InputError(path_ + ": no camera with id " + std::to_string(camera_id));
}

std::int64_t ColmapDatabase::VerifiedPairs() const {
  Statement s(db_, path_, "SELECT COUNT(*) FROM two_view_geometries WHERE rows > 0");
  return s.Step() ? sqlite3_column_int64(s.get(), 0) : 0;
}

std::int64_t ColmapPairId(std::int64_t image_id1, std::int64_t image_id2) {
  constexpr std::int64_t kMaxImages = 2147483647;
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  return kMaxImages * image_id1 + image_id2;
}

}  // namespace flue::io

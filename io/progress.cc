#include "io/progress.h"

#include "io/error.h"

namespace flue {

void ReportProgress(const ProgressCallback& callback, const Progress& progress) {
  if (callback && !callback(progress)) throw Cancelled();
}

}  // namespace flue

// An edit of a store that other processes may be reading — replicas serving
// the same file, offline renders. Stores are read `immutable` (no locks, no
// change expected), so the file being read is never written: the store is
// copied beside itself, the copy edited in one SQLite transaction, synced and
// renamed over the store. A reader that has the old file open keeps reading
// it whole (store/node_store.h); whoever opens the path next reads the edited
// one. The cost is a copy of the store per edit (a reflink where the file
// system has them), the same order as the edit itself, which reads every
// cluster to find parents.
#pragma once
#include <functional>
#include <string>

#include "store/store_edit.h"

namespace boxwood {

// Runs `edit` on a copy of the store at `path` and, if it returns, puts the
// copy in the store's place. Throws what `edit` throws (nothing is changed
// then), StoreError, or std::runtime_error for a failed copy or rename.
void edit_store_copy(const std::string& path, const std::function<void(StoreEditor&)>& edit);

}  // namespace boxwood

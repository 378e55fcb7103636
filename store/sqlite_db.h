// A thin RAII layer over the SQLite C API: a connection and prepared
// statements whose failures become StoreErrors naming the file. Only store/
// sees SQLite.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace boxwood {

enum class OpenMode {
  Create,     // read-write, creating the file (a build)
  ReadWrite,  // an existing file
  Immutable,  // read-only, no locks, no journal looked for (rendering)
};

class Database {
 public:
  Database(const std::string& path, OpenMode mode);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql);
  // Closes now, reporting a failure (the destructor cannot).
  void close();
  sqlite3* handle() const { return db_; }
  const std::string& name() const { return name_; }
  // Throws StoreError: "name: doing: SQLite's message".
  [[noreturn]] void fail(const std::string& doing) const;

 private:
  sqlite3* db_ = nullptr;
  std::string name_;
};

class Statement {
 public:
  Statement(Database& db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, int64_t v);
  Statement& bind_blob(int index, std::string_view v);
  Statement& bind_text(int index, std::string_view v);
  // Steps once: true when a row is ready, false when done.
  bool step();
  void reset();
  int64_t column_int64(int col) const;
  // Valid until the next step or reset.
  std::string_view column_blob(int col) const;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace boxwood

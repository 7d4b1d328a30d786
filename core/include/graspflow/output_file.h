// A file that a run writes, replaced only when the writing succeeded.
//
// The text goes to a temporary file beside `path` (PATH.partial-PID-N), which
// replaces `path` in one rename on commit(); a failed or interrupted run
// removes it and leaves an existing file whole. A path that exists and is not
// a regular file (/dev/stdout, a FIFO, a device: renaming over it would
// replace it), or one opened `in_place` (followed live with tail -f), is
// written directly. Every failure throws std::runtime_error with the reason.
#pragma once

#include <cstdio>
#include <string>

namespace graspflow {

/// Throws std::runtime_error unless `folder` exists as a writable folder or
/// could be created (its nearest existing ancestor is a writable folder).
/// Creates nothing.
void check_folder_creatable(const std::string& folder);
/// Creates `folder` and its parents; throws std::runtime_error naming it.
void create_folder(const std::string& folder);

class OutputFile {
 public:
  /// Checks the place (a folder is an error; the nearest existing part of its
  /// folder must be a writable folder). Nothing is created or opened:
  /// building a graph (validate, dot) must not touch the file system.
  explicit OutputFile(std::string path, bool in_place = false);
  ~OutputFile();  ///< not committed: the temporary file goes, `path` is untouched
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// Creates and removes the temporary file: throws now, not at the first
  /// frame, when the place is not writable (nothing to check on a FIFO or a
  /// device: opening one may wait for its reader).
  void check_writable() const;
  /// When the run starts: creates the parent folders, then check_writable().
  void prepare() const;
  bool is_open() const { return file_ != nullptr; }
  void open();
  void write(const std::string& text);
  void flush();
  /// Closes and moves the text into place.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, temp_;
  bool special_ = false;   ///< exists and is not a regular file
  bool in_place_ = false;
  std::FILE* file_ = nullptr;
};

}  // namespace graspflow

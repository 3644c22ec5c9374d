// apps/io is filled by its file-format modules; this translation unit keeps the library non-empty.
namespace mapfix::io {
int ioLibraryVersion() { return 1; }
}  // namespace mapfix::io

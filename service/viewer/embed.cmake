# Writes OUT, a C++ file holding the viewer's files (FILES, in DIR) as string
# literals, so the binary serves its viewer from anywhere.
# Usage: cmake -DDIR=... -DOUT=... -DFILES=a,b,c -P embed.cmake
string(REPLACE "," ";" FILES "${FILES}")
set(code "// Generated from service/viewer by embed.cmake: do not edit.\n")
string(APPEND code "#include \"service/viewer_assets.h\"\n\nnamespace boxwood {\n\n")
string(APPEND code "const std::vector<Asset>& viewer_assets() {\n  static const std::vector<Asset> assets = {\n")
foreach(f IN LISTS FILES)
  file(READ "${DIR}/${f}" content)
  string(FIND "${content}" ")BOXWOOD_ASSET" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${f} contains the literal's delimiter")
  endif()
  string(APPEND code "      {\"${f}\", R\"BOXWOOD_ASSET(${content})BOXWOOD_ASSET\"},\n")
endforeach()
string(APPEND code "  };\n  return assets;\n}\n\n}  // namespace boxwood\n")
file(WRITE "${OUT}" "${code}")

# Writes a C++ source that holds a text file as one string: run as
#   cmake -DINPUT=file -DOUTPUT=file.cc -DNAME=kSymbol -DNAMESPACE=ns -P embed_text.cmake
# The text goes into a raw string literal (delimiter ffembed), so a file must not contain
# ')ffembed"'; that is checked.
file(READ "${INPUT}" content)
string(FIND "${content}" ")ffembed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )ffembed\"")
endif()
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${INPUT} by cmake/embed_text.cmake; do not edit.\n"
  "namespace ${NAMESPACE} {\n"
  "extern const char ${NAME}[];\n"
  "const char ${NAME}[] = R\"ffembed(${content})ffembed\";\n"
  "}  // namespace ${NAMESPACE}\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")

# Writes the text of INPUT as a C++ raw string constant NAME into OUTPUT.
file(READ "${INPUT}" CONTENT)
file(WRITE "${OUTPUT}" "#pragma once\n// Generated from ${INPUT}; edit that file.\ninline constexpr const char ${NAME}[] = R\"flotilla_xml(${CONTENT})flotilla_xml\";\n")

# SPDX-License-Identifier: MIT
# Embed a text file into a C source as a NUL-terminated byte array (run at build time):
#   cmake -DIN=app/viewer.html -DOUT=viewer_html.c -DNAME=lh_viewer_html -P cmake/embed.cmake
# gives  const unsigned char NAME[] = {...};  const unsigned long NAME_len = <bytes, no NUL>;
file(READ "${IN}" hex HEX)
string(LENGTH "${hex}" n2)
math(EXPR n "${n2} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)"
  "\\1\n" bytes "${bytes}")
file(WRITE "${OUT}.tmp" "/* generated from ${IN} by cmake/embed.cmake: do not edit */\n"
  "extern const unsigned char ${NAME}[];\nextern const unsigned long ${NAME}_len;\n"
  "const unsigned char ${NAME}[] = {\n${bytes}0x00};\n"
  "const unsigned long ${NAME}_len = ${n}UL;\n")
file(RENAME "${OUT}.tmp" "${OUT}")

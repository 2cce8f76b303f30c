# The .brk file format: writer, reader, streamed bricker with levels of detail.
set(BRICKRAY_FORMAT_SOURCES)
set(BRICKRAY_FORMAT_DEPS)

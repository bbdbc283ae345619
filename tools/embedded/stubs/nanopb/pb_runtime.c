/* Stand-ins for the nanopb 0.4.8 runtime (tools/embedded_check.py, master_wifi): the four
 * nanopb runtime functions the core calls, so that the image links. The nanopb runtime
 * (pb_encode.c, pb_decode.c, pb_common.c) is not available as source here: Debian ships only its
 * headers and an x86-64 libprotobuf-nanopb.a. Its flash is therefore NOT in the master image
 * figures (the check prints this); the generated message descriptors (milabot.pb.c) are. The
 * stubs touch their arguments through volatile stores so the descriptors the core passes stay
 * referenced. */
#include <pb_decode.h>
#include <pb_encode.h>

static volatile const void* volatile pb_stub_sink;

pb_ostream_t pb_ostream_from_buffer(pb_byte_t* buf, size_t bufsize) {
  pb_ostream_t stream = {0};
  stream.state = buf;
  stream.max_size = bufsize;
  return stream;
}

pb_istream_t pb_istream_from_buffer(const pb_byte_t* buf, size_t msglen) {
  pb_istream_t stream = {0};
  stream.state = (void*)buf;
  stream.bytes_left = msglen;
  return stream;
}

bool pb_encode(pb_ostream_t* stream, const pb_msgdesc_t* fields, const void* src_struct) {
  pb_stub_sink = fields;
  pb_stub_sink = src_struct;
  stream->bytes_written = stream->max_size;
  return pb_stub_sink != 0;
}

bool pb_decode(pb_istream_t* stream, const pb_msgdesc_t* fields, void* dest_struct) {
  pb_stub_sink = fields;
  pb_stub_sink = dest_struct;
  stream->bytes_left = 0;
  return pb_stub_sink != 0;
}

// The floor of cpp-httplib's serving on this machine: a server that does nothing but answer every
// GET with the same bytes, from memory, without a copy, with blendtile-server's thread pool and
// keep-alive settings. bench/serve_vs_nginx.sh measures it beside blendtile-server and nginx, so
// the part of the gap that is the library's own shows.
//   blendtile_httplib_floor FILE PORT
#include <httplib.h>

#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: blendtile_httplib_floor FILE PORT\n";
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  auto body = std::make_shared<const std::string>(std::istreambuf_iterator<char>(in),
                                                  std::istreambuf_iterator<char>());
  httplib::Server server;
  server.new_task_queue = [] { return new httplib::ThreadPool(256); };
  server.set_tcp_nodelay(true);
  server.set_keep_alive_max_count(10000);
  server.Get(".*", [body](const httplib::Request&, httplib::Response& res) {
    res.set_content_provider(body->size(), "image/png",
                             [body](size_t offset, size_t length, httplib::DataSink& sink) {
                               return sink.write(body->data() + offset, length);
                             });
  });
  return server.listen("127.0.0.1", std::stoi(argv[2])) ? 0 : 1;
}

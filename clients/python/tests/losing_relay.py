"""A TCP relay that loses one answer: what a lab script meets when its connection breaks
after the server took its request.

It relays connections to the server at ``upstream``, except the first: that request is
passed on whole, the server's answer is awaited (by then the server has committed what the
request asked for) and thrown away, and the connection is closed. Used by the Python
client's tests, and run as a program by the MATLAB/Octave client's (``python3
losing_relay.py http://127.0.0.1:PORT`` prints the relay's address, then relays until it
is stopped).
"""

from __future__ import annotations

import re
import socket
import sys
import threading


class LosingRelay:
    """Relays TCP connections to ``upstream``, except that the answer to the first
    connection's request is thrown away and that connection closed once the server has
    had time to commit: the client sent a submission and never learns what became of it.
    """

    def __init__(self, upstream: str) -> None:
        host, port = upstream.removeprefix("http://").rsplit(":", 1)
        self.upstream = (host, int(port))
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.url = f"http://127.0.0.1:{self.listener.getsockname()[1]}"
        self.connections = 0
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            self.connections += 1
            server = socket.create_connection(self.upstream)
            if self.connections == 1:
                threading.Thread(target=self._lose, args=(client, server), daemon=True).start()
            else:
                for source, sink in ((client, server), (server, client)):
                    threading.Thread(target=self._pump, args=(source, sink), daemon=True).start()

    @staticmethod
    def _pump(source: socket.socket, sink: socket.socket) -> None:
        try:
            while chunk := source.recv(65536):
                sink.sendall(chunk)
        except OSError:
            pass
        finally:
            for end in (source, sink):
                try:
                    end.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass

    @staticmethod
    def _lose(client: socket.socket, server: socket.socket) -> None:
        client.settimeout(5)
        server.settimeout(5)
        request = b""
        while b"\r\n\r\n" not in request:
            request += client.recv(65536)
        head, _, body = request.partition(b"\r\n\r\n")
        length = int(re.search(rb"(?i)content-length:\s*(\d+)", head).group(1))
        while len(body) < length:
            body += client.recv(65536)
        server.sendall(head + b"\r\n\r\n" + body)
        server.recv(65536)  # the answer, once the job is committed: thrown away
        client.close()
        server.close()

    def close(self) -> None:
        self.listener.close()


def main() -> None:
    relay = LosingRelay(sys.argv[1])
    print(relay.url, flush=True)
    threading.Event().wait()


if __name__ == "__main__":
    main()

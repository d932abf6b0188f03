"""A raw-socket HTTP/1.1 client for the hostile battery: sends exactly the bytes given (invalid
UTF-8, control bytes, malformed framing), reads one answer and checks the rules every refusal
keeps (status, problem+json body, valid UTF-8, no foreign file content)."""

import json
import socket

# Bytes that must never appear in an answer: /etc/passwd, an SQLite file, /proc/self/environ.
SECRETS = (b"root:x:0:0", b"SQLite format 3", b"PATH=/")


class Answer:
    def __init__(self, status, headers, body):
        self.status = status
        self.headers = headers
        self.body = body

    def header(self, name):
        return self.headers.get(name.lower(), "")


def _read_answer(sock, timeout_s):
    sock.settimeout(timeout_s)
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        if not chunk:
            break
        data += chunk
    if b"\r\n\r\n" not in data:
        return None
    head, _, rest = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split(" ")[1])
    headers = {}
    for line in lines[1:]:
        k, _, v = line.partition(":")
        headers[k.strip().lower()] = v.strip()
    if "content-length" in headers:
        n = int(headers["content-length"])
        while len(rest) < n:
            chunk = sock.recv(65536)
            if not chunk:
                break
            rest += chunk
        body = rest[:n]
    elif headers.get("transfer-encoding", "").lower() == "chunked":
        while not rest.endswith(b"0\r\n\r\n"):
            chunk = sock.recv(65536)
            if not chunk:
                break
            rest += chunk
        body, buf = b"", rest
        while buf:
            size_line, _, buf = buf.partition(b"\r\n")
            size = int(size_line.split(b";")[0], 16)
            if size == 0:
                break
            body += buf[:size]
            buf = buf[size + 2:]
    else:
        while True:
            chunk = sock.recv(65536)
            if not chunk:
                break
            rest += chunk
        body = rest
    return Answer(status, headers, body)


def send_raw(port, data: bytes, timeout_s=15.0):
    """Sends `data` on a new connection and returns the first Answer (None if the server
    closed without one)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout_s) as s:
        s.sendall(data)
        try:
            s.shutdown(socket.SHUT_WR)
        except OSError:
            pass
        try:
            return _read_answer(s, timeout_s)
        except (ConnectionResetError, socket.timeout):
            return None


def request_bytes(method=b"GET", target=b"/", headers=None, body=b"", token=None,
                  version=b"HTTP/1.1"):
    """One request as bytes; Host, Connection: close and Content-Length are added unless given."""
    hs = dict(headers or {})
    hs.setdefault(b"Host", b"127.0.0.1")
    hs.setdefault(b"Connection", b"close")
    if token is not None:
        hs.setdefault(b"Authorization", b"Bearer " + token.encode())
    if body:
        hs.setdefault(b"Content-Length", str(len(body)).encode())
    out = method + b" " + target + b" " + version + b"\r\n"
    for k, v in hs.items():
        out += k + b": " + v + b"\r\n"
    return out + b"\r\n" + body


def check_refusal(a: Answer, statuses=range(400, 500)):
    """A refusal: a status in `statuses`, an RFC 7807 body in valid UTF-8 whose status matches,
    and nothing from a file outside the web root. Returns the problem."""
    assert a is not None, "the server closed the connection without an answer"
    assert a.status in statuses, (a.status, a.body[:300])
    for s in SECRETS:
        assert s not in a.body, a.body[:300]
    assert a.header("content-type").startswith("application/problem+json"), a.headers
    text = a.body.decode("utf-8")  # raises on invalid UTF-8
    p = json.loads(text)
    assert p["status"] == a.status, p
    assert isinstance(p.get("title"), str) and p["title"], p
    return p

// Requests as the contract test sends them: over a plain socket, one connection each, the target
// sent as written (no normalising of "..", no re-encoding), the body whole or in chunks. The
// answer is read to the end of the connection, whatever became of the writing: a server that
// refuses a body part-way answers and closes, and a client that stops at its failed write (as
// node's own does, with EPIPE) would never see the answer.
import net from "node:net";
import zlib from "node:zlib";

// send(base, {method, target, headers, body, chunked}) → {status, headers, body: Buffer}
export async function send(base, request) {
  // A body the server refused part-way can lose its answer all the same, when the refusal and
  // the close come between a check for an answer and the next write; that try is made again.
  for (let attempt = 1; ; attempt++) {
    const { res, error, cutShort } = await sendOnce(base, request);
    if (res) return res;
    if (!cutShort || attempt === 3) throw error;
  }
}

function sendOnce(base, { method = "GET", target, headers = {}, body, chunked = false }) {
  const url = new URL(base);
  const data = body === undefined ? null : Buffer.from(body);
  const head = [`${method} ${target} HTTP/1.1`, `Host: ${url.host}`, "Connection: close"];
  for (const [k, v] of Object.entries(headers)) head.push(`${k}: ${v}`);
  // A POST, PUT or PATCH says it has no body, as HTTP clients do (the server would wait for one).
  if (!data && ["POST", "PUT", "PATCH"].includes(method)) head.push("Content-Length: 0");
  if (data && !chunked) head.push(`Content-Length: ${data.length}`);
  if (data && chunked) head.push("Transfer-Encoding: chunked");
  return new Promise((resolve) => {
    let sent = 0;
    const reject = (error) => resolve({ error, cutShort: data !== null && sent < data.length });
    const socket = net.connect({ host: url.hostname, port: Number(url.port) });
    const received = [];
    let answered = false;
    socket.setTimeout(30000, () => socket.destroy(new Error(`${method} ${target}: no answer in 30 s`)));
    socket.on("data", (d) => {
      answered = true;
      received.push(d);
    });
    socket.on("error", (e) => {
      if (!["EPIPE", "ECONNRESET"].includes(e.code)) reject(e);
    });
    socket.on("close", () => {
      try {
        resolve({ res: parse(Buffer.concat(received), method) });
      } catch (e) {
        reject(new Error(`${method} ${target}: ${e.message}`));
      }
    });
    socket.on("connect", () => {
      socket.write(head.join("\r\n") + "\r\n\r\n");
      if (!data) return;
      // A pause after each piece lets an early answer be read before the next is written: once
      // the server has closed, a write fails (EPIPE) and node drops what was not yet read.
      const next = () => {
        if (answered || socket.destroyed) return;
        if (sent >= data.length) return chunked && socket.write("0\r\n\r\n");
        const piece = data.subarray(sent, sent + 16384);
        sent += piece.length;
        socket.write(chunked ? Buffer.concat([Buffer.from(piece.length.toString(16) + "\r\n"), piece,
                                              Buffer.from("\r\n")]) : piece,
                     () => setTimeout(() => setImmediate(next), 1));
      };
      next();
    });
  });
}

// One HTTP/1.1 response: status line, headers (lower-case names), and the body by its length or
// its chunks.
function parse(bytes, method) {
  const end = bytes.indexOf("\r\n\r\n");
  if (end < 0) throw new Error(`no complete answer (${bytes.length} bytes)`);
  const [statusLine, ...lines] = bytes.subarray(0, end).toString("latin1").split("\r\n");
  const status = Number(statusLine.split(" ")[1]);
  const headers = {};
  for (const line of lines) {
    const colon = line.indexOf(":");
    const name = line.slice(0, colon).trim().toLowerCase();
    const value = line.slice(colon + 1).trim();
    headers[name] = name in headers ? `${headers[name]}, ${value}` : value;
  }
  let rest = bytes.subarray(end + 4);
  if (method === "HEAD" || status === 304 || status === 204) rest = Buffer.alloc(0);
  else if (/chunked/i.test(headers["transfer-encoding"] ?? "")) {
    const parts = [];
    for (;;) {
      const eol = rest.indexOf("\r\n");
      const size = parseInt(rest.subarray(0, eol).toString("latin1"), 16);
      if (!(size > 0)) break;
      parts.push(rest.subarray(eol + 2, eol + 2 + size));
      rest = rest.subarray(eol + 2 + size + 2);
    }
    rest = Buffer.concat(parts);
  } else if (headers["content-length"] !== undefined) {
    const length = Number(headers["content-length"]);
    if (rest.length < length) throw new Error(`body cut short: ${rest.length} of ${length} bytes`);
    rest = rest.subarray(0, length);
  }
  return { status, headers, body: rest };
}

// A multipart/form-data body with the boundary "XyZ".
export function multipart(parts) {
  const chunks = [];
  for (const [name, data] of parts) {
    chunks.push(Buffer.from(`--XyZ\r\nContent-Disposition: form-data; name="${name}"; ` +
                            `filename="f"\r\nContent-Type: application/octet-stream\r\n\r\n`));
    chunks.push(Buffer.from(data), Buffer.from("\r\n"));
  }
  chunks.push(Buffer.from("--XyZ--\r\n"));
  return Buffer.concat(chunks);
}

// An 8-bit RGBA PNG of a smooth pattern: a texture that has every channel, made here. Its header
// may declare another size than its pixels have (a decompression bomb's header).

// CRC-32 of PNG chunks (ISO 3309). Debian 12's Node 18 has no zlib.crc32 (Node 20.15 added it).
const crcTable = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
export function rgbaPng(width, height, declared = { width, height }) {
  const rows = [];
  for (let y = 0; y < height; y++) {
    const row = Buffer.alloc(1 + 4 * width);
    for (let x = 0; x < width; x++) {
      row.set([(x * 255) / width, (y * 255) / height, ((x + y) * 127) / width, 128 + x], 1 + 4 * x);
    }
    rows.push(row);
  }
  const chunk = (type, data) => {
    const head = Buffer.alloc(8);
    head.writeUInt32BE(data.length, 0);
    head.write(type, 4, "latin1");
    const crc = Buffer.alloc(4);
    crc.writeUInt32BE(crc32(Buffer.concat([head.subarray(4), data])), 0);
    return Buffer.concat([head, data, crc]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(declared.width, 0);
  ihdr.writeUInt32BE(declared.height, 4);
  ihdr.set([8, 6, 0, 0, 0], 8);
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk("IHDR", ihdr),
                        chunk("IDAT", zlib.deflateSync(Buffer.concat(rows))),
                        chunk("IEND", Buffer.alloc(0))]);
}

// The width and height a PNG's header declares.
export function pngSize(bytes) {
  if (bytes.length < 24 || bytes.toString("latin1", 12, 16) !== "IHDR") return null;
  return { width: bytes.readUInt32BE(16), height: bytes.readUInt32BE(20) };
}

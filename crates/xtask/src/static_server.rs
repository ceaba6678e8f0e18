//! A small static file server for the built page: `GET`/`HEAD` of files under one folder, a
//! Content-Type from the file's extension (`application/wasm` for `.wasm`, which
//! `WebAssembly.instantiateStreaming` requires), 404 for anything missing, and no way out of
//! the folder. Text and wasm go compressed to a client that accepts it — brotli where it is
//! accepted (the wasm module in about 74 % of gzip's bytes), else gzip — each compressed once
//! per file version and encoding and kept; every file has an ETag (its size and modification
//! time), so a reload that still has it gets `304 Not Modified` instead of the module again.
//! Each connection gets a thread and is closed after one response.

use std::collections::HashMap;
use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, UNIX_EPOCH};

use anyhow::{Context, Result, anyhow};
use flate2::Compression;
use flate2::write::GzEncoder;

/// The longest request head (request line and headers) read before answering 400.
const MAX_HEAD_BYTES: usize = 16 * 1024;

/// How long a connection may sit idle before it is dropped.
const IO_TIMEOUT: Duration = Duration::from_secs(30);

/// brotli's quality (0–11) and window (log2 of bytes): 5 compresses the page's module (24 MB
/// then) in about a second (optimised) to 74 % of gzip's size; 9 gains 5 % more for four times
/// the wait, and 11 little more for minutes.
const BROTLI_QUALITY: u32 = 5;
const BROTLI_WINDOW: u32 = 22;

/// A content coding the server sends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Coding {
    Brotli,
    Gzip,
}

impl Coding {
    /// Its name in `Accept-Encoding` and `Content-Encoding`.
    fn name(self) -> &'static str {
        match self {
            Coding::Brotli => "br",
            Coding::Gzip => "gzip",
        }
    }

    /// The best coding an `Accept-Encoding` value accepts: brotli, then gzip (a coding
    /// listed with `q=0` is refused).
    fn chosen(accept: &str) -> Option<Coding> {
        let weight = |coding: Coding| {
            accept
                .split(',')
                .filter_map(|entry| {
                    let mut parts = entry.split(';');
                    (parts.next()?.trim() == coding.name()).then(|| {
                        parts
                            .find_map(|p| p.trim().strip_prefix("q=")?.trim().parse::<f32>().ok())
                            .unwrap_or(1.0)
                    })
                })
                .fold(0.0, f32::max)
        };
        [Coding::Brotli, Coding::Gzip]
            .into_iter()
            .find(|&c| weight(c) > 0.0)
    }

    /// `file` in this coding. brotli gets the whole file in one write: fed in small pieces
    /// its faster qualities compress the module markedly worse (4.58 MB instead of 3.90 MB at
    /// quality 5).
    fn compress(self, file: &mut File) -> io::Result<Vec<u8>> {
        let mut plain = Vec::new();
        file.read_to_end(&mut plain)?;
        match self {
            Coding::Brotli => {
                let mut encoder = brotli::CompressorWriter::new(
                    Vec::new(),
                    1 << 16,
                    BROTLI_QUALITY,
                    BROTLI_WINDOW,
                );
                encoder.write_all(&plain)?;
                // Ends the stream and hands back the bytes.
                Ok(encoder.into_inner())
            }
            Coding::Gzip => {
                let mut encoder = GzEncoder::new(Vec::new(), Compression::default());
                encoder.write_all(&plain)?;
                encoder.finish()
            }
        }
    }
}

/// The compressed bodies made so far, by file, ETag (a changed file gets a new one) and coding.
type CompressedCache = Mutex<HashMap<(PathBuf, String, Coding), Arc<Vec<u8>>>>;

/// A static file server running on a background thread; stopped by [`StaticServer::stop`] or
/// when dropped.
pub struct StaticServer {
    /// The bound address (with the real port when port 0 was asked for).
    addr: SocketAddr,
    /// Set to ask the accept loop to finish.
    stop: Arc<AtomicBool>,
    /// The accept loop; `None` once joined.
    thread: Option<JoinHandle<()>>,
}

impl StaticServer {
    /// Binds `addr` (port 0 picks a free port) and serves the files under `root` from a
    /// background thread.
    pub fn start(root: &Path, addr: impl ToSocketAddrs) -> Result<Self> {
        let root = root
            .canonicalize()
            .with_context(|| format!("the folder to serve, {}, is missing", root.display()))?;
        let listener = TcpListener::bind(addr).context("binding the static server's socket")?;
        let addr = listener
            .local_addr()
            .context("reading the static server's address")?;
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let stop = Arc::clone(&stop);
            let root = Arc::new(root);
            std::thread::Builder::new()
                .name("static-server".into())
                .spawn(move || accept_loop(&listener, &root, &stop))
                .context("starting the static server thread")?
        };
        Ok(Self {
            addr,
            stop,
            thread: Some(thread),
        })
    }

    /// The page's address, `http://IP:PORT/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Serves until the process ends (the accept loop only returns if asked to stop).
    pub fn wait(mut self) -> Result<()> {
        match self.thread.take() {
            Some(thread) => thread
                .join()
                .map_err(|_| anyhow!("the static server thread panicked")),
            None => Ok(()),
        }
    }

    /// Stops accepting connections and waits for the accept loop to finish.
    pub fn stop(mut self) {
        self.shut_down();
    }

    /// Sets the stop flag, wakes the blocked `accept` with a connection of our own, and joins.
    fn shut_down(&mut self) {
        let Some(thread) = self.thread.take() else {
            return;
        };
        self.stop.store(true, Ordering::SeqCst);
        // If this connect fails the listener is already gone and the loop has ended.
        let _ = TcpStream::connect_timeout(&self.addr, Duration::from_secs(1));
        let _ = thread.join();
    }
}

impl Drop for StaticServer {
    fn drop(&mut self) {
        self.shut_down();
    }
}

/// Accepts connections until `stop` is set, one thread per connection.
fn accept_loop(listener: &TcpListener, root: &Arc<PathBuf>, stop: &AtomicBool) {
    let compressed: Arc<CompressedCache> = Arc::default();
    for stream in listener.incoming() {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        let Ok(stream) = stream else { continue };
        let root = Arc::clone(root);
        let compressed = Arc::clone(&compressed);
        let spawned = std::thread::Builder::new()
            .name("static-conn".into())
            .spawn(move || {
                // A client that hangs up mid-response is not our problem.
                let _ = handle(stream, &root, &compressed);
            });
        if let Err(err) = spawned {
            eprintln!("static server: cannot start a connection thread: {err}");
        }
    }
}

/// Reads one request from `stream` and answers it.
fn handle(stream: TcpStream, root: &Path, compressed: &CompressedCache) -> io::Result<()> {
    stream.set_read_timeout(Some(IO_TIMEOUT))?;
    stream.set_write_timeout(Some(IO_TIMEOUT))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut out = BufWriter::new(stream);
    let head = read_head(&mut reader)?;
    let mut parts = head
        .as_ref()
        .map(|h| h.request_line.as_str())
        .unwrap_or_default()
        .split_whitespace();
    let (Some(method), Some(target)) = (parts.next(), parts.next()) else {
        respond_text(&mut out, 400, "Bad Request", "malformed request\n", true)?;
        return close_after_error(out, reader);
    };
    let with_body = match method {
        "GET" => true,
        "HEAD" => false,
        _ => {
            respond_text(
                &mut out,
                405,
                "Method Not Allowed",
                "GET or HEAD only\n",
                true,
            )?;
            return close_after_error(out, reader);
        }
    };
    let Some(path) = resolve(root, target) else {
        eprintln!("static server: 404 {target}");
        return respond_text(&mut out, 404, "Not Found", "not found\n", with_body);
    };
    let head = head.unwrap_or_default();
    let mut file = File::open(&path)?;
    let metadata = file.metadata()?;
    let etag = etag(&metadata);
    // `no-cache`: the browser keeps the file but asks each time whether it changed.
    let validators = format!("ETag: {etag}\r\nCache-Control: no-cache\r\n");
    if head
        .header("if-none-match")
        .is_some_and(|tags| tags.split(',').any(|t| t.trim() == etag))
    {
        write!(
            out,
            "HTTP/1.1 304 Not Modified\r\n{validators}Connection: close\r\n\r\n"
        )?;
        return out.flush();
    }
    let coding = head
        .header("accept-encoding")
        .filter(|_| compressible(&path))
        .and_then(Coding::chosen);
    let kind = content_type(&path);
    if let Some(coding) = coding {
        let body = compressed_body(compressed, &path, &etag, coding, &mut file)?;
        write!(
            out,
            "HTTP/1.1 200 OK\r\nContent-Type: {kind}\r\nContent-Encoding: {}\r\n\
             Vary: Accept-Encoding\r\nContent-Length: {}\r\n{validators}Connection: close\r\n\r\n",
            coding.name(),
            body.len()
        )?;
        if with_body {
            out.write_all(&body)?;
        }
        return out.flush();
    }
    write!(
        out,
        "HTTP/1.1 200 OK\r\nContent-Type: {kind}\r\nContent-Length: {}\r\n\
         Vary: Accept-Encoding\r\n{validators}Connection: close\r\n\r\n",
        metadata.len()
    )?;
    if with_body {
        io::copy(&mut file, &mut out)?;
    }
    out.flush()
}

/// A file version's validator: its size and modification time.
fn etag(metadata: &std::fs::Metadata) -> String {
    let modified = metadata
        .modified()
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos());
    format!("\"{:x}-{modified:x}\"", metadata.len())
}

/// Whether a file is worth compressing (text and wasm; images are compressed already).
fn compressible(path: &Path) -> bool {
    !matches!(
        content_type(path),
        "image/png" | "image/x-icon" | "application/octet-stream"
    )
}

/// `file` in `coding`, made once per file version and kept in `cache`.
fn compressed_body(
    cache: &CompressedCache,
    path: &Path,
    etag: &str,
    coding: Coding,
    file: &mut File,
) -> io::Result<Arc<Vec<u8>>> {
    let key = (path.to_path_buf(), etag.to_owned(), coding);
    if let Some(body) = cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
        return Ok(body);
    }
    let body = Arc::new(coding.compress(file)?);
    if let Ok(mut c) = cache.lock() {
        c.insert(key, Arc::clone(&body));
    }
    Ok(body)
}

/// Closes a connection whose request was refused unread: stops writing, then reads (and drops)
/// what the client still sends, so the kernel does not reset the connection before the client
/// has read the answer.
fn close_after_error(out: BufWriter<TcpStream>, mut reader: impl Read) -> io::Result<()> {
    let stream = out.into_inner().map_err(io::IntoInnerError::into_error)?;
    stream.shutdown(Shutdown::Write)?;
    stream.set_read_timeout(Some(Duration::from_secs(1)))?;
    let _ = io::copy(&mut reader.by_ref().take(1 << 20), &mut io::sink());
    Ok(())
}

/// A request's head: its first line and its headers (names in lower case).
#[derive(Debug, Default)]
struct Head {
    request_line: String,
    headers: Vec<(String, String)>,
}

impl Head {
    /// The value of header `name` (lower case), if given.
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Reads the request head, or `None` when it is malformed or longer than [`MAX_HEAD_BYTES`].
fn read_head(reader: &mut impl BufRead) -> io::Result<Option<Head>> {
    let mut head: Option<Head> = None;
    let mut total = 0;
    loop {
        let mut line = String::new();
        let read = reader
            .by_ref()
            .take((MAX_HEAD_BYTES - total) as u64 + 1)
            .read_line(&mut line)?;
        total += read;
        if read == 0 || total > MAX_HEAD_BYTES {
            return Ok(None);
        }
        let line = line.trim_end_matches(['\r', '\n']);
        if line.is_empty() {
            return Ok(head);
        }
        match &mut head {
            None => {
                head = Some(Head {
                    request_line: line.to_owned(),
                    headers: Vec::new(),
                });
            }
            Some(h) => {
                if let Some((name, value)) = line.split_once(':') {
                    h.headers
                        .push((name.trim().to_ascii_lowercase(), value.trim().to_owned()));
                }
            }
        }
    }
}

/// Writes a small plain-text response.
fn respond_text(
    out: &mut impl Write,
    code: u16,
    reason: &str,
    body: &str,
    with_body: bool,
) -> io::Result<()> {
    write!(
        out,
        "HTTP/1.1 {code} {reason}\r\nContent-Type: text/plain; charset=utf-8\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if with_body {
        out.write_all(body.as_bytes())?;
    }
    out.flush()
}

/// The file under `root` that the request target names, or `None` when there is none or the
/// target tries to leave `root` (`..`, an absolute or encoded path, a link pointing outside).
/// A folder means its `index.html`; the query string and fragment are ignored.
fn resolve(root: &Path, target: &str) -> Option<PathBuf> {
    let path = target.split(['?', '#']).next()?;
    let path = percent_decode(path.strip_prefix('/')?)?;
    let mut file = root.to_path_buf();
    for segment in path.split('/') {
        match segment {
            "" | "." => {}
            // `\` would be a separator on Windows; `:` a drive. Neither names a file of ours.
            _ if segment.contains(['\\', ':', '\0']) => return None,
            _ => match Path::new(segment).components().next() {
                Some(Component::Normal(_)) => file.push(segment),
                _ => return None,
            },
        }
    }
    if file.is_dir() {
        file.push("index.html");
    }
    let real = file.canonicalize().ok()?;
    (real.starts_with(root) && real.is_file()).then_some(real)
}

/// Decodes `%XX` escapes; `None` for a bad escape or a result that is not UTF-8.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            decoded.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(decoded).ok()
}

/// The Content-Type for a file, from its extension.
fn content_type(path: &Path) -> &'static str {
    let extension = path
        .extension()
        .and_then(|ext| ext.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("html" | "htm") => "text/html; charset=utf-8",
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("json" | "map") => "application/json",
        Some("ico") => "image/x-icon",
        Some("txt") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch folder with a tiny site, removed when dropped.
    struct Site {
        dir: PathBuf,
    }

    impl Site {
        fn new(name: &str) -> Result<Self> {
            let dir = std::env::temp_dir().join(format!("xtask-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(dir.join("site/sub"))?;
            std::fs::write(dir.join("site/index.html"), "<!doctype html>hi")?;
            std::fs::write(dir.join("site/app.wasm"), b"\0asm")?;
            std::fs::write(dir.join("site/app.js"), "export {}")?;
            std::fs::write(dir.join("site/sub/index.html"), "sub")?;
            std::fs::write(dir.join("site/a b.css"), "body{}")?;
            std::fs::write(dir.join("secret.txt"), "secret")?;
            Ok(Self { dir })
        }

        fn root(&self) -> Result<PathBuf> {
            Ok(self.dir.join("site").canonicalize()?)
        }
    }

    impl Drop for Site {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }

    /// Sends `request` and returns the whole response as text.
    fn fetch(server: &StaticServer, request: &str) -> Result<String> {
        let mut stream = TcpStream::connect(server.addr)?;
        stream.write_all(request.as_bytes())?;
        let mut response = String::new();
        stream.read_to_string(&mut response)?;
        Ok(response)
    }

    fn get(server: &StaticServer, path: &str) -> Result<String> {
        fetch(server, &format!("GET {path} HTTP/1.1\r\nHost: x\r\n\r\n"))
    }

    /// The raw response (head and body bytes) to `request`.
    fn fetch_bytes(server: &StaticServer, request: &str) -> Result<(String, Vec<u8>)> {
        let mut stream = TcpStream::connect(server.addr)?;
        stream.write_all(request.as_bytes())?;
        let mut response = Vec::new();
        stream.read_to_end(&mut response)?;
        let split = response
            .windows(4)
            .position(|w| w == b"\r\n\r\n")
            .context("no end of head")?;
        let head = String::from_utf8(response[..split].to_vec())?;
        Ok((head, response[split + 4..].to_vec()))
    }

    #[test]
    fn compresses_for_clients_that_accept_it_and_revalidates_with_etags() -> Result<()> {
        use flate2::read::GzDecoder;
        let site = Site::new("gzip")?;
        let script = "console.log('siams');\n".repeat(200);
        std::fs::write(site.root()?.join("big.js"), &script)?;
        let server = StaticServer::start(&site.root()?, "127.0.0.1:0")?;
        let ask = |extra: &str| {
            fetch_bytes(
                &server,
                &format!("GET /big.js HTTP/1.1\r\nHost: x\r\n{extra}\r\n"),
            )
        };
        // brotli where it is accepted (as Chromium asks, also on plain-HTTP localhost).
        let (head, body) = ask("Accept-Encoding: gzip, deflate, br, zstd\r\n")?;
        assert!(head.contains("Content-Encoding: br\r\n"), "{head}");
        assert!(head.contains("Vary: Accept-Encoding\r\n"));
        assert!(body.len() < script.len() / 10, "{} bytes", body.len());
        let mut plain = String::new();
        brotli::Decompressor::new(body.as_slice(), 4096).read_to_string(&mut plain)?;
        assert_eq!(plain, script);
        // gzip for a client without brotli, or one that refuses it.
        for accept in ["gzip, deflate", "br;q=0, gzip;q=0.5", "gzip;q=1.0, br; q=0"] {
            let (head, body) = ask(&format!("Accept-Encoding: {accept}\r\n"))?;
            assert!(
                head.contains("Content-Encoding: gzip\r\n"),
                "{accept}: {head}"
            );
            let mut plain = String::new();
            GzDecoder::new(body.as_slice()).read_to_string(&mut plain)?;
            assert_eq!(plain, script);
        }
        assert!(
            !ask("Accept-Encoding: gzip;q=0, identity\r\n")?
                .0
                .contains("Content-Encoding")
        );
        // Without Accept-Encoding: the file as it is.
        let (head, body) = ask("")?;
        assert!(!head.contains("Content-Encoding"), "{head}");
        assert_eq!(body, script.as_bytes());
        // The ETag: the same for both, and a 304 for a client that has it.
        let etag = head
            .lines()
            .find_map(|l| l.strip_prefix("ETag: "))
            .context("an ETag")?
            .to_owned();
        let (head, body) = ask(&format!("If-None-Match: {etag}\r\n"))?;
        assert!(head.starts_with("HTTP/1.1 304 Not Modified\r\n"), "{head}");
        assert!(body.is_empty());
        assert!(
            ask("If-None-Match: \"other\"\r\n")?
                .0
                .starts_with("HTTP/1.1 200 ")
        );
        // Images are sent as they are.
        std::fs::write(site.root()?.join("i.png"), b"\x89PNG")?;
        let (head, _) = fetch_bytes(
            &server,
            "GET /i.png HTTP/1.1\r\nAccept-Encoding: gzip\r\n\r\n",
        )?;
        assert!(!head.contains("Content-Encoding"), "{head}");
        server.stop();
        Ok(())
    }

    #[test]
    fn resolves_files_and_folders() -> Result<()> {
        let site = Site::new("resolve")?;
        let root = site.root()?;
        assert_eq!(resolve(&root, "/"), Some(root.join("index.html")));
        assert_eq!(
            resolve(&root, "/app.wasm?v=1#x"),
            Some(root.join("app.wasm"))
        );
        assert_eq!(resolve(&root, "/sub/"), Some(root.join("sub/index.html")));
        assert_eq!(resolve(&root, "/sub"), Some(root.join("sub/index.html")));
        assert_eq!(resolve(&root, "/a%20b.css"), Some(root.join("a b.css")));
        assert_eq!(
            resolve(&root, "/./sub/./index.html"),
            Some(root.join("sub/index.html"))
        );
        assert_eq!(resolve(&root, "/missing.js"), None);
        Ok(())
    }

    #[test]
    fn refuses_to_leave_the_root() -> Result<()> {
        let site = Site::new("traversal")?;
        let root = site.root()?;
        for target in [
            "/../secret.txt",
            "/sub/../../secret.txt",
            "/%2e%2e/secret.txt",
            "/%2E%2E%2Fsecret.txt",
            "/..%5csecret.txt",
            "//etc/passwd",
            "/%2fetc%2fpasswd",
            "secret.txt",
            "/%zz",
            "/%00",
        ] {
            assert_eq!(resolve(&root, target), None, "{target}");
        }
        Ok(())
    }

    #[test]
    fn content_types_follow_the_extension() {
        assert_eq!(content_type(Path::new("a/app_bg.wasm")), "application/wasm");
        assert_eq!(
            content_type(Path::new("index.html")),
            "text/html; charset=utf-8"
        );
        assert_eq!(
            content_type(Path::new("x.mjs")),
            "text/javascript; charset=utf-8"
        );
        assert_eq!(
            content_type(Path::new("x.JS")),
            "text/javascript; charset=utf-8"
        );
        assert_eq!(content_type(Path::new("s.css")), "text/css; charset=utf-8");
        assert_eq!(content_type(Path::new("i.svg")), "image/svg+xml");
        assert_eq!(content_type(Path::new("i.png")), "image/png");
        assert_eq!(content_type(Path::new("d.json")), "application/json");
        assert_eq!(content_type(Path::new("blob")), "application/octet-stream");
    }

    #[test]
    fn serves_over_http() -> Result<()> {
        let site = Site::new("http")?;
        let server = StaticServer::start(&site.root()?, "127.0.0.1:0")?;
        assert!(server.url().starts_with("http://127.0.0.1:"));

        let index = get(&server, "/")?;
        assert!(index.starts_with("HTTP/1.1 200 OK\r\n"), "{index}");
        assert!(index.contains("Content-Type: text/html; charset=utf-8\r\n"));
        assert!(index.contains("Content-Length: 17\r\n"));
        assert!(index.ends_with("\r\n\r\n<!doctype html>hi"));

        let wasm = get(&server, "/app.wasm")?;
        assert!(
            wasm.contains("Content-Type: application/wasm\r\n"),
            "{wasm}"
        );

        let head = fetch(&server, "HEAD /app.js HTTP/1.1\r\n\r\n")?;
        assert!(head.contains("Content-Length: 9\r\n"), "{head}");
        assert!(head.ends_with("\r\n\r\n"));

        assert!(get(&server, "/nope.js")?.starts_with("HTTP/1.1 404 "));
        assert!(get(&server, "/../secret.txt")?.starts_with("HTTP/1.1 404 "));
        assert!(fetch(&server, "POST / HTTP/1.1\r\n\r\n")?.starts_with("HTTP/1.1 405 "));
        assert!(fetch(&server, "\r\n")?.starts_with("HTTP/1.1 400 "));
        let huge = format!(
            "GET / HTTP/1.1\r\nX: {}\r\n\r\n",
            "a".repeat(MAX_HEAD_BYTES)
        );
        assert!(fetch(&server, &huge)?.starts_with("HTTP/1.1 400 "));

        let addr = server.addr;
        server.stop();
        assert!(
            TcpStream::connect(addr).is_err(),
            "still listening after stop"
        );
        Ok(())
    }
}

//! The guard between a client's socket and hyper: it watches a connection's bytes to time
//! and bound request heads, and answers what it refuses with problem documents.
//!
//! A connection is in one of three phases, told apart from its bytes alone:
//!
//! - **idle**: nothing received since the last answer began (or since it opened). After
//!   the idle timeout of no traffic the guard ends the input, and hyper closes the
//!   connection without a word (a kept-alive connection nobody uses);
//! - **head**: the first bytes of a request have arrived, not yet its blank line. It must
//!   be complete within the header timeout of its first byte (else `408
//!   header_timeout`), its request line within the line limit (`414 uri_too_long`), its
//!   line and headers within the head limit and field count (`431 headers_too_large`);
//! - **message**: the head is complete; the body and the handler are timed by the
//!   router, not here. The first bytes written back that are not an interim `1xx`
//!   answer return the connection to idle.
//!
//! A refusal is written by the guard itself, as a whole response that closes the
//! connection; hyper is then told the input ended, and closes without answering. When
//! hyper refuses a head itself (one it cannot parse: 400, or its own limits), it writes a
//! bodiless answer; the guard recognises that answer and writes the problem document in
//! its place. Either way, before closing, the guard reads and discards what the client
//! still sends for up to [`super::LINGER`], so the close does not reset the answer away.
//!
//! A refusal is written in the language the head's `Accept-Language` fields choose, as far
//! as they arrived before it. A request line too long is refused once the fields after it
//! have arrived (or another limit is broken first): the guard reads past the rest of the
//! line, up to [`MAX_SKIPPED_LINE`] bytes that count towards no limit but the header
//! timeout, and passes none of it (nor the fields) to hyper.
//!
//! Only bytes that can start a request head (an upper-case method, or the blank lines a
//! client may send before one) are policed as a head; anything else is left to hyper's
//! parser, whose refusal is rewritten as above.

use super::reply::{Refusal, hypers_own_refusal, response};
use super::{ConnectionLimits, LINGER, MAX_HEADERS};
use crate::i18n::Language;
use std::io;
use std::pin::Pin;
use std::task::{Context, Poll, ready};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::time::{Instant, Sleep};

/// The limits a guard applies.
#[derive(Debug, Clone, Copy)]
struct HeadLimits {
    header_timeout: Duration,
    idle_timeout: Duration,
    max_line: usize,
    max_head: usize,
}

/// Where a connection is (see the module documentation).
#[derive(Debug)]
enum Phase {
    Idle,
    Head(HeadScan),
    Message,
}

/// A problem response the guard writes in place of the connection's own traffic.
struct Answer {
    bytes: Vec<u8>,
    sent: usize,
    /// Bytes of hyper's write to report as written once the answer is out (a rewrite of
    /// hyper's own refusal); `None` when the guard answered on its own.
    replaces: Option<usize>,
}

/// How far the end of a refused connection has got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ending {
    /// Serving normally.
    No,
    /// Writing the answer, then shutting the write side, then discarding input.
    Answering,
    Flushing,
    ShuttingDown,
    Lingering,
    /// Finished: every read is the end of input.
    Done,
}

pub(super) struct Guard<S> {
    inner: S,
    limits: HeadLimits,
    phase: Phase,
    /// The deadline of the idle or head phase, or of finishing a refused connection.
    timer: Pin<Box<Sleep>>,
    answer: Option<Answer>,
    ending: Ending,
    /// The language of the last complete head, for hyper's refusal of it.
    language: Language,
}

/// What becomes of bytes read from the client.
#[derive(Debug, PartialEq, Eq)]
enum Read {
    /// hyper reads them.
    Pass,
    /// They belong to a head that will be refused, once it has been read.
    Withhold,
    /// The connection is refused, in this language; hyper reads the end of input.
    Refuse(Refusal, Language),
}

/// What a scan of a head's bytes found.
#[derive(Debug, PartialEq, Eq)]
enum Scan {
    Incomplete,
    Complete,
    Refused(Refusal),
}

/// Counts of a request head read so far.
#[derive(Debug, Default)]
struct HeadScan {
    /// Bytes of the head so far.
    len: usize,
    /// Bytes of the current line so far, its CR included.
    line: usize,
    /// Whether the last byte of the current line was a CR.
    cr: bool,
    /// Complete non-empty lines: the request line and header fields.
    lines: usize,
    /// Whether the request line broke the line limit: its `414` waits for the fields.
    overlong: bool,
    /// Bytes of the overlong request line read past the limit.
    skipped: usize,
    accept_language: AcceptLanguage,
}

/// Most bytes of an overlong request line read past its limit, in search of the fields
/// (and their language) after it; a longer line is refused without them.
const MAX_SKIPPED_LINE: usize = 1 << 20;

/// The name of the field a head's language comes from, lower case, with its colon.
const ACCEPT_LANGUAGE: &[u8] = b"accept-language:";

/// At most this many bytes of `Accept-Language` values are kept (ranges past them are
/// not needed to choose between the two languages the server speaks).
const MAX_ACCEPT_LANGUAGE: usize = 256;

/// The `Accept-Language` fields of a head, picked out of its bytes as they pass.
#[derive(Debug, Default)]
struct AcceptLanguage {
    /// How many bytes of the current line match [`ACCEPT_LANGUAGE`]; `None` on the
    /// request line and once the line's name differs.
    matched: Option<usize>,
    /// The fields' values so far, joined by commas.
    values: String,
}

impl AcceptLanguage {
    /// A header field's line begins.
    fn field_begins(&mut self) {
        self.matched = Some(0);
    }

    fn byte(&mut self, b: u8) {
        let Some(matched) = self.matched else {
            return;
        };
        if matched < ACCEPT_LANGUAGE.len() {
            self.matched =
                (b.to_ascii_lowercase() == ACCEPT_LANGUAGE[matched]).then_some(matched + 1);
            if self.matched == Some(ACCEPT_LANGUAGE.len()) && !self.values.is_empty() {
                self.values.push(',');
            }
        } else if self.values.len() < MAX_ACCEPT_LANGUAGE && (b == b' ' || b.is_ascii_graphic()) {
            self.values.push(char::from(b));
        }
    }

    fn language(&self) -> Language {
        Language::negotiate(&self.values)
    }
}

impl HeadScan {
    fn feed(&mut self, bytes: &[u8], limits: &HeadLimits) -> Scan {
        for &b in bytes {
            if self.overlong && self.lines == 0 && b != b'\n' {
                self.skipped += 1;
                if self.skipped > MAX_SKIPPED_LINE {
                    return Scan::Refused(Refusal::LineTooLong(limits.max_line));
                }
                continue;
            }
            self.len += 1;
            if b == b'\n' {
                let empty = self.line == 0 || (self.line == 1 && self.cr);
                if empty && self.lines > 0 {
                    return if self.overlong {
                        Scan::Refused(Refusal::LineTooLong(limits.max_line))
                    } else {
                        Scan::Complete
                    };
                }
                // An empty line before the request line is tolerated (RFC 9112 §2.2).
                if !empty {
                    self.lines += 1;
                    if self.lines > MAX_HEADERS + 1 {
                        let refusal = Refusal::TooManyHeaders(MAX_HEADERS);
                        return Scan::Refused(self.first(limits, refusal));
                    }
                    self.accept_language.field_begins();
                }
                self.line = 0;
                self.cr = false;
            } else {
                self.accept_language.byte(b);
                self.line += 1;
                self.cr = b == b'\r';
                if self.lines == 0 && self.line > limits.max_line {
                    self.overlong = true;
                }
            }
            if self.len > limits.max_head {
                let refusal = Refusal::HeadTooLarge(limits.max_head);
                return Scan::Refused(self.first(limits, refusal));
            }
        }
        Scan::Incomplete
    }

    /// The first limit the head broke: its request line's, else `other`.
    fn first(&self, limits: &HeadLimits, other: Refusal) -> Refusal {
        if self.overlong {
            Refusal::LineTooLong(limits.max_line)
        } else {
            other
        }
    }
}

/// Whether `bytes` can start a request head: a method is upper-case letters, and blank
/// lines may come before the request line.
fn starts_a_head(bytes: &[u8]) -> bool {
    bytes
        .first()
        .is_some_and(|b| b.is_ascii_uppercase() || *b == b'\r' || *b == b'\n')
}

/// Whether `bytes` begin an interim (`1xx`) answer, after which the same request goes on.
fn is_interim(bytes: &[u8]) -> bool {
    bytes.len() >= 10 && bytes.starts_with(b"HTTP/1.") && bytes[9] == b'1'
}

impl<S> Guard<S> {
    pub(super) fn new(inner: S, limits: &ConnectionLimits) -> Self {
        let limits = HeadLimits {
            header_timeout: limits.header_timeout,
            idle_timeout: limits.idle_timeout,
            max_line: limits.max_request_line_bytes(),
            max_head: limits.max_header_bytes,
        };
        Self {
            inner,
            timer: Box::pin(tokio::time::sleep(limits.idle_timeout)),
            limits,
            phase: Phase::Idle,
            answer: None,
            ending: Ending::No,
            language: Language::En,
        }
    }

    fn set_timer(&mut self, after: Duration) {
        self.timer.as_mut().reset(Instant::now() + after);
    }

    /// Follows bytes read from the client: what to do with them.
    fn on_read(&mut self, bytes: &[u8]) -> Read {
        if matches!(self.phase, Phase::Idle) {
            if !starts_a_head(bytes) {
                self.phase = Phase::Message;
                return Read::Pass;
            }
            self.phase = Phase::Head(HeadScan::default());
            self.set_timer(self.limits.header_timeout);
        }
        let Phase::Head(scan) = &mut self.phase else {
            return Read::Pass;
        };
        match scan.feed(bytes, &self.limits) {
            Scan::Incomplete if scan.overlong => Read::Withhold,
            Scan::Incomplete => Read::Pass,
            Scan::Complete => {
                self.language = scan.accept_language.language();
                self.phase = Phase::Message;
                Read::Pass
            }
            Scan::Refused(refusal) => Read::Refuse(refusal, scan.accept_language.language()),
        }
    }

    /// Follows bytes written to the client.
    fn on_written(&mut self, bytes: &[u8]) {
        match self.phase {
            Phase::Message if !is_interim(bytes) => {
                self.phase = Phase::Idle;
                self.set_timer(self.limits.idle_timeout);
            }
            Phase::Idle => self.set_timer(self.limits.idle_timeout),
            _ => {}
        }
    }

    /// Starts ending the connection with `bytes` (`replaces`: see [`Answer`]).
    fn begin_answer(&mut self, bytes: Vec<u8>, replaces: Option<usize>) {
        self.answer = Some(Answer {
            bytes,
            sent: 0,
            replaces,
        });
        self.ending = Ending::Answering;
        self.set_timer(LINGER);
    }
}

impl<S: AsyncRead + AsyncWrite + Unpin> Guard<S> {
    /// Drives the end of a refused connection: the answer, the shutdown of the write side,
    /// and reading what the client still sends until it stops or [`LINGER`] has passed.
    /// Failures of a client that went away end it early; it always ends.
    fn poll_end(&mut self, cx: &mut Context<'_>) -> Poll<()> {
        loop {
            if self.ending != Ending::Done && self.timer.as_mut().poll(cx).is_ready() {
                self.ending = Ending::Done;
            }
            match self.ending {
                Ending::No | Ending::Done => return Poll::Ready(()),
                Ending::Answering => {
                    let Some(answer) = self.answer.as_mut() else {
                        self.ending = Ending::Flushing;
                        continue;
                    };
                    if answer.sent == answer.bytes.len() {
                        self.ending = Ending::Flushing;
                        continue;
                    }
                    match ready!(
                        Pin::new(&mut self.inner).poll_write(cx, &answer.bytes[answer.sent..])
                    ) {
                        Ok(0) | Err(_) => self.ending = Ending::Done,
                        Ok(n) => answer.sent += n,
                    }
                }
                Ending::Flushing => match ready!(Pin::new(&mut self.inner).poll_flush(cx)) {
                    Ok(()) => self.ending = Ending::ShuttingDown,
                    Err(_) => self.ending = Ending::Done,
                },
                Ending::ShuttingDown => match ready!(Pin::new(&mut self.inner).poll_shutdown(cx)) {
                    Ok(()) => self.ending = Ending::Lingering,
                    Err(_) => self.ending = Ending::Done,
                },
                Ending::Lingering => {
                    let mut scratch = [0u8; 4096];
                    let mut discard = ReadBuf::new(&mut scratch);
                    match ready!(Pin::new(&mut self.inner).poll_read(cx, &mut discard)) {
                        Ok(()) if !discard.filled().is_empty() => {}
                        _ => self.ending = Ending::Done,
                    }
                }
            }
        }
    }
}

impl<S: AsyncRead + AsyncWrite + Unpin> AsyncRead for Guard<S> {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        loop {
            if this.ending != Ending::No {
                // The connection is being refused: hyper reads the end of input once it is.
                ready!(this.poll_end(cx));
                return Poll::Ready(Ok(()));
            }
            if matches!(this.phase, Phase::Idle | Phase::Head(_))
                && this.timer.as_mut().poll(cx).is_ready()
            {
                let Phase::Head(scan) = &this.phase else {
                    // Idle too long: the end of input, and hyper closes the connection.
                    return Poll::Ready(Ok(()));
                };
                let timeout = Refusal::HeaderTimeout(this.limits.header_timeout);
                let refusal = scan.first(&this.limits, timeout);
                let language = scan.accept_language.language();
                this.begin_answer(response(&refusal.problem(), language), None);
                continue;
            }
            let before = buf.filled().len();
            ready!(Pin::new(&mut this.inner).poll_read(cx, buf))?;
            let ended = buf.filled().len() == before;
            match this.on_read(&buf.filled()[before..]) {
                Read::Pass => return Poll::Ready(Ok(())),
                // The client stopped sending: hyper reads the end of input.
                Read::Withhold if ended => return Poll::Ready(Ok(())),
                Read::Withhold => buf.set_filled(before),
                Read::Refuse(refusal, language) => {
                    // hyper never sees the refused bytes; it reads the end of input instead.
                    buf.set_filled(before);
                    this.begin_answer(response(&refusal.problem(), language), None);
                }
            }
        }
    }
}

impl<S: AsyncRead + AsyncWrite + Unpin> AsyncWrite for Guard<S> {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        if this.ending == Ending::No
            && let Some(status) = hypers_own_refusal(buf)
        {
            let problem = Refusal::Unparsable(status).problem();
            this.begin_answer(response(&problem, this.language), Some(buf.len()));
        }
        if this.ending != Ending::No {
            // Whatever hyper writes now is replaced by (or comes after) the guard's answer.
            let replaces = this.answer.as_ref().and_then(|a| a.replaces);
            ready!(this.poll_end(cx));
            return Poll::Ready(Ok(replaces.unwrap_or(buf.len()).min(buf.len())));
        }
        let n = ready!(Pin::new(&mut this.inner).poll_write(cx, buf))?;
        this.on_written(&buf[..n]);
        Poll::Ready(Ok(n))
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        if this.ending != Ending::No {
            ready!(this.poll_end(cx));
            return Poll::Ready(Ok(()));
        }
        Pin::new(&mut this.inner).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        if this.ending != Ending::No {
            ready!(this.poll_end(cx));
            return Poll::Ready(Ok(()));
        }
        Pin::new(&mut this.inner).poll_shutdown(cx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: HeadLimits = HeadLimits {
        header_timeout: Duration::from_secs(10),
        idle_timeout: Duration::from_secs(60),
        max_line: 64,
        max_head: 256,
    };

    fn scan(chunks: &[&[u8]]) -> Scan {
        let mut s = HeadScan::default();
        for c in chunks {
            match s.feed(c, &LIMITS) {
                Scan::Incomplete => {}
                done => return done,
            }
        }
        Scan::Incomplete
    }

    #[test]
    fn a_head_is_complete_at_its_blank_line_however_it_is_split() {
        let head = b"GET /health HTTP/1.1\r\nHost: localhost\r\n\r\n";
        assert_eq!(scan(&[head]), Scan::Complete);
        let bytes: Vec<&[u8]> = head.chunks(1).collect();
        assert_eq!(scan(&bytes), Scan::Complete);
        assert_eq!(scan(&[b"\r\nGET / HTTP/1.1\nHost: a\n\n"]), Scan::Complete);
        assert_eq!(scan(&[b"GET / HTTP/1.1\r\nHost: a\r\n"]), Scan::Incomplete);
    }

    #[test]
    fn long_lines_large_heads_and_many_fields_are_refused() {
        let line = format!("GET /{} HTTP/1.1\r\n\r\n", "a".repeat(80));
        assert_eq!(
            scan(&[line.as_bytes()]),
            Scan::Refused(Refusal::LineTooLong(64))
        );
        let big = format!("GET / HTTP/1.1\r\nX-A: {}\r\n\r\n", "b".repeat(300));
        assert_eq!(
            scan(&[big.as_bytes()]),
            Scan::Refused(Refusal::HeadTooLarge(256))
        );
        let many = HeadLimits {
            max_head: 1 << 20,
            ..LIMITS
        };
        let mut s = HeadScan::default();
        let fields = "X: 1\r\n".repeat(MAX_HEADERS + 1);
        let head = format!("GET / HTTP/1.1\r\n{fields}\r\n");
        assert_eq!(
            s.feed(head.as_bytes(), &many),
            Scan::Refused(Refusal::TooManyHeaders(MAX_HEADERS))
        );
    }

    #[test]
    fn an_overlong_request_line_is_refused_once_its_fields_have_arrived() {
        let line = format!("GET /{} HTTP/1.1\r\n", "a".repeat(10_000));
        let mut s = HeadScan::default();
        for chunk in line.as_bytes().chunks(700) {
            assert_eq!(s.feed(chunk, &LIMITS), Scan::Incomplete);
        }
        // The skipped part of the line counts towards no head limit.
        assert!(s.overlong && s.len <= LIMITS.max_head, "{s:?}");
        assert_eq!(
            s.feed(b"Accept-Language: pt-BR\r\n", &LIMITS),
            Scan::Incomplete
        );
        assert_eq!(
            s.feed(b"\r\n", &LIMITS),
            Scan::Refused(Refusal::LineTooLong(64))
        );
        assert_eq!(s.accept_language.language(), Language::PtBr);
        // Whatever other limit the fields break, the line's refusal comes first.
        let big = format!(
            "GET /{} HTTP/1.1\r\nX: {}\r\n",
            "a".repeat(80),
            "b".repeat(300)
        );
        assert_eq!(
            scan(&[big.as_bytes()]),
            Scan::Refused(Refusal::LineTooLong(64))
        );
        // A line past what the guard reads through is refused without its fields.
        let endless = vec![b'a'; MAX_SKIPPED_LINE + 100];
        assert_eq!(
            scan(&[b"GET /", &endless]),
            Scan::Refused(Refusal::LineTooLong(64))
        );
    }

    #[test]
    fn the_language_comes_from_the_accept_language_fields_as_they_arrive() {
        let head = b"GET /accept-language:pt HTTP/1.1\r\nHost: a\r\nACCEPT-Language: de;q=0.1\r\n\
                     X-Accept-Language: en\r\naccept-language:  pt-BR\r\n";
        let mut s = HeadScan::default();
        for chunk in head.chunks(3) {
            assert_eq!(s.feed(chunk, &LIMITS), Scan::Incomplete);
        }
        assert_eq!(s.accept_language.values, " de;q=0.1,  pt-BR");
        assert_eq!(s.accept_language.language(), Language::PtBr);
        let mut none = HeadScan::default();
        none.feed(
            b"GET /x?accept-language:pt HTTP/1.1\r\nHost: a\r\n",
            &LIMITS,
        );
        assert_eq!(none.accept_language.language(), Language::En);
        let mut long = HeadScan::default();
        let value = format!("GET / HTTP/1.1\r\nAccept-Language: {}\r\n", "x".repeat(500));
        let roomy = HeadLimits {
            max_head: 1 << 20,
            ..LIMITS
        };
        long.feed(value.as_bytes(), &roomy);
        assert_eq!(long.accept_language.values.len(), MAX_ACCEPT_LANGUAGE);
    }

    #[test]
    fn only_what_can_start_a_request_is_policed_and_interim_answers_keep_the_request() {
        assert!(starts_a_head(b"POST /x"));
        assert!(starts_a_head(b"\r\nGET"));
        assert!(!starts_a_head(b"{\"json\": 1}"));
        assert!(!starts_a_head(b"get / HTTP/1.1"));
        assert!(is_interim(b"HTTP/1.1 100 Continue\r\n\r\n"));
        assert!(!is_interim(b"HTTP/1.1 200 OK\r\n"));
        assert!(!is_interim(b"{\"a\"}"));
    }
}

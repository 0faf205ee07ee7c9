// Server-sent events over fetch(): EventSource cannot send the
// Authorization header the API needs, so the job pages read the
// text/event-stream body themselves.  The parser is pure (text in, events
// out) so that node can test it without a browser.

// An incremental parser of the text/event-stream format (WHATWG HTML
// §9.2.6): feed it chunks of text as they arrive; it returns the complete
// events seen so far as {event, data, id} objects (event defaults to
// "message"; multi-line data joined with "\n").  Partial lines stay buffered.
export class SseParser {
  constructor() {
    this.buffer = '';
    this.event = '';
    this.data = [];
    this.id = '';
  }

  // Parse one chunk; returns the array of events it completed.
  feed(chunk) {
    this.buffer += chunk;
    const out = [];
    // Lines end in CRLF, LF or CR; a CR at the very end may be half of a
    // CRLF, so keep it buffered until the next chunk.
    for (;;) {
      const m = /\r\n|\n|\r(?!$)/.exec(this.buffer);
      if (!m) break;
      const line = this.buffer.slice(0, m.index);
      this.buffer = this.buffer.slice(m.index + m[0].length);
      this.#line(line, out);
    }
    return out;
  }

  // One line of the stream: a field, a comment or the blank line that
  // dispatches the event being built.
  #line(line, out) {
    if (line === '') {
      if (this.data.length > 0) {
        out.push({ event: this.event || 'message', data: this.data.join('\n'), id: this.id });
      }
      this.event = '';
      this.data = [];
      return;
    }
    if (line.startsWith(':')) return;           // comment / keep-alive
    const colon = line.indexOf(':');
    const field = colon < 0 ? line : line.slice(0, colon);
    let value = colon < 0 ? '' : line.slice(colon + 1);
    if (value.startsWith(' ')) value = value.slice(1);
    if (field === 'event') this.event = value;
    else if (field === 'data') this.data.push(value);
    else if (field === 'id') this.id = value;
    // "retry" and unknown fields are ignored: the caller decides when to
    // reconnect (it falls back to polling).
  }
}

// Read an event-stream Response body, calling onEvent({event, data, id})
// for each event; resolves when the server ends the stream, rejects on a
// network error or when signal aborts.
export async function readEventStream(response, onEvent, signal) {
  const reader = response.body.getReader();
  const decoder = new TextDecoder('utf-8');
  const parser = new SseParser();
  try {
    for (;;) {
      if (signal && signal.aborted) throw new DOMException('aborted', 'AbortError');
      const { value, done } = await reader.read();
      if (done) break;
      for (const ev of parser.feed(decoder.decode(value, { stream: true }))) onEvent(ev);
    }
    for (const ev of parser.feed(decoder.decode() + '\n\n')) onEvent(ev);
  } finally {
    reader.releaseLock();
  }
}

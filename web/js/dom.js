// Tiny DOM helpers shared by the pages.

// Create element tag with attributes attrs (on* keys become listeners;
// null/undefined/false values are left out) and children (strings, nodes,
// arrays; null skipped).
export function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k.startsWith('on') && typeof v === 'function') e.addEventListener(k.slice(2), v);
    else if (k === 'value') e.value = v;
    else if (k === 'checked') e.checked = !!v;
    // Through the CSSOM: the Content-Security-Policy (default-src 'self')
    // refuses style attributes set as markup, not properties set by script.
    else if (k === 'style') e.style.cssText = String(v);
    else e.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children.flat(Infinity)) {
    if (c === null || c === undefined || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

// Offer blob as a download called filename.
export function downloadBlob(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = el('a', { href: url, download: filename });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

// Offer text as a download.
export function downloadText(text, filename, type) {
  downloadBlob(new Blob([text], { type: type || 'text/plain' }), filename);
}

// A file-name-safe form of s.
export function slug(s) {
  return String(s).toLowerCase().replace(/[^a-z0-9]+/g, '-').replace(/^-|-$/g, '') || 'plot';
}

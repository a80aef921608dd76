// Starts the viewer of the single-file page. The viewer's code is gzip + base-128 text in the
// non-executed block #hp-viewer: unpacked in memory and run as a blob: script (no network involved;
// the page's Content-Security-Policy allows this script by its hash, and blob: scripts).
// window.heritageBase128 is also how the viewer reads the model blocks.
(function () {
  function fail(text) {
    var box = document.getElementById('hp-message');
    if (box) { box.textContent = text; box.hidden = false; }
  }
  // Base-128 text (publisher/builders/html/escape.py): 7 bits per character, most significant first;
  // a character from 0x100 carries an escaped group (NUL, CR, "<", DEL) and the group after it, one
  // from 0x300 an escaped last group.
  var UNSAFE = [0x00, 0x0D, 0x3C, 0x7F];
  function base128(text) {
    var n = text.length, groups = n, i, c;
    for (i = 0; i < n; i++) { c = text.charCodeAt(i); if (c >= 0x100 && c < 0x300) groups++; }
    var out = new Uint8Array(Math.floor(groups * 7 / 8)), size = out.length;
    var acc = 0, bits = 0, j = 0;
    for (i = 0; i < n; i++) {
      c = text.charCodeAt(i);
      if (c < 0x80) {
        acc = (acc << 7) | c; bits += 7;
      } else if (c < 0x300) {
        acc = (acc << 14) | (UNSAFE[(c - 0x100) >> 7] << 7) | (c & 0x7F); bits += 14;
        if (bits >= 16) { bits -= 8; if (j < size) out[j++] = (acc >> bits) & 0xFF; }
      } else {
        acc = (acc << 7) | UNSAFE[c - 0x300]; bits += 7;
      }
      if (bits >= 8) { bits -= 8; if (j < size) out[j++] = (acc >> bits) & 0xFF; }
      acc &= (1 << bits) - 1;
    }
    return out;
  }
  window.heritageBase128 = base128;
  if (typeof DecompressionStream !== 'function') {
    fail('This browser is too old to unpack the 3D viewer: use a current Firefox, Chrome, Edge or Safari.');
    return;
  }
  var bytes = base128(document.getElementById('hp-viewer').textContent);
  var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
  new Response(stream).blob().then(function (code) {
    var script = document.createElement('script');
    script.src = URL.createObjectURL(new Blob([code], { type: 'text/javascript' }));
    document.body.appendChild(script);
  }, function (err) {
    fail('The 3D viewer could not be unpacked: ' + err);
  });
})();

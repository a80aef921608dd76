// Starts the viewer of the single-file page. The viewer's code is gzip bytes in the non-executed block
// #hp-viewer: unpacked in memory and run as a blob: script (no network involved; the page's
// Content-Security-Policy allows this script by its hash, and blob: scripts).
// window.heritageOctets is also how the viewer reads the model blocks.
(function () {
  function fail(text) {
    var box = document.getElementById('hp-message');
    if (box) { box.textContent = text; box.hidden = false; }
  }
  // Raw blocks (publisher/builders/html/octets.py): the page is windows-1252, so each byte is one
  // character, bytes 0x80-0x9F the characters of HIGH; NUL, CR, "<" and ESC itself are written as ESC
  // and the byte + 0x40.
  var HIGH = '\u20ac\u0081\u201a\u0192\u201e\u2026\u2020\u2021\u02c6\u2030\u0160\u2039\u0152\u008d\u017d\u008f' +
    '\u0090\u2018\u2019\u201c\u201d\u2022\u2013\u2014\u02dc\u2122\u0161\u203a\u0153\u009d\u017e\u0178';
  var ESCAPE = 0x1b, SHIFT = 0x40;
  var BYTE = new Int16Array(0x2123).fill(-1); // character code -> byte (-1: not a character of the page's)
  for (var c = 0; c < 0x100; c++) if (c < 0x80 || c >= 0xa0) BYTE[c] = c;
  for (var k = 0; k < HIGH.length; k++) BYTE[HIGH.charCodeAt(k)] = 0x80 + k;
  function octets(text) {
    var n = text.length, out = new Uint8Array(n), i = 0, j = 0, b;
    while (i < n) {
      b = BYTE[text.charCodeAt(i++)];
      if (b === ESCAPE) b = BYTE[text.charCodeAt(i++)] - SHIFT;
      if (!(b >= 0)) throw new Error('the page\'s data is damaged (was it saved again in another encoding?)');
      out[j++] = b;
    }
    return out.subarray(0, j);
  }
  window.heritageOctets = octets;
  if (document.characterSet !== 'windows-1252') { // e.g. a web server that sends "charset=utf-8"
    fail('This page was read as ' + document.characterSet + ' instead of windows-1252, so its 3D data ' +
      'cannot be unpacked. Open the file from disk, serve it without a charset (or with ' +
      'charset=windows-1252), or publish the html/ folder on the web server instead.');
    return;
  }
  if (typeof DecompressionStream !== 'function') {
    fail('This browser is too old to unpack the 3D viewer: use a current Firefox, Chrome, Edge or Safari.');
    return;
  }
  var bytes;
  try {
    bytes = octets(document.getElementById('hp-viewer').textContent);
  } catch (err) {
    fail('The 3D viewer could not be unpacked: ' + err.message);
    return;
  }
  var stream = new DecompressionStream('gzip'), writer = stream.writable.getWriter();
  writer.write(bytes).catch(function () {}); // in one write (see payload.js); failures reject the read
  writer.close().catch(function () {});
  new Response(stream.readable).blob().then(function (code) {
    var script = document.createElement('script');
    script.src = URL.createObjectURL(new Blob([code], { type: 'text/javascript' }));
    document.body.appendChild(script);
  }, function (err) {
    fail('The 3D viewer could not be unpacked: ' + err);
  });
})();

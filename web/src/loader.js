// Starts the report's ES modules without a server or network: each module's
// text sits in a <script type="text/plain" data-module=NAME> element; it
// becomes a blob: URL, with the import specifiers of the modules before it
// rewritten to their blob: URLs (a module loaded from a blob: URL cannot
// resolve relative or bare specifiers itself). Modules are listed in
// dependency order.
(function () {
  'use strict';
  // Import specifier -> module name, as the sources and three.js write them.
  const SPECIFIERS = {
    './three.core.js': 'three-core',
    'three': 'three',
    'three/addons/controls/OrbitControls.js': 'orbit-controls',
    './viewer.js': 'viewer',
    './plots.js': 'plots',
    './strip.js': 'strip',
  };
  const urls = {};
  const fail = (e) => {
    window.__popslamError = String(e && e.stack || e);
    console.error('popslam report: ' + window.__popslamError);
  };
  try {
    let main = null;
    for (const el of document.querySelectorAll('script[data-module]')) {
      const text = el.textContent.replace(/(\bfrom\s*|\bimport\s*)(['"])([^'"]+)\2/g, (m, kw, q, spec) => {
        // Unknown or not yet defined (a specifier in a comment of the module
        // itself, as OrbitControls' usage line): left as it is.
        const url = urls[SPECIFIERS[spec]];
        return url ? kw + q + url + q : m;
      });
      urls[el.dataset.module] = URL.createObjectURL(new Blob([text], { type: 'text/javascript' }));
      main = urls[el.dataset.module];
    }
    window.__popslamLoaderMs = performance.now();
    import(main).catch(fail);
  } catch (e) {
    fail(e);
  }
})();

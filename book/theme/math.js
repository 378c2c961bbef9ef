// Typesets the course's equations: book/mathtext.py marks each one as
// <span class="math" data-tex="TEX">the course's plain text</span> (a <div> when displayed).
// A formula KaTeX cannot read throws, which the browser check (book/check.py) reports.
(function () {
    "use strict";
    function typeset() {
        document.querySelectorAll(".math[data-tex]").forEach(function (element) {
            katex.render(element.dataset.tex, element, {
                displayMode: element.classList.contains("display"),
                throwOnError: true,
            });
            element.classList.add("typeset");
        });
    }
    if (document.readyState === "loading") {
        document.addEventListener("DOMContentLoaded", typeset);
    } else {
        typeset();
    }
})();

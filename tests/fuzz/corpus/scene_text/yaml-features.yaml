a: [1, {b: 2}]
? complex
: key
&x y: *x
--- 
...

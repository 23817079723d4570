// The entry point (index.html loads it): the analysis page's composition root.
// (The reassembly workflow's page picker replaces this file when it lands.)
import './analysis-main';

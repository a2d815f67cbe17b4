// keeps the library non-empty until sources land

// A parameter may be called `require`: in an equation, a function and a `require` it is a
// name, and the model compiles.

model_dsl::model! {
    pub model RequireParam {
        params { require }
        states { x }

        fn twice(require) { require * 2 }
        require * der(x) == -twice(x);
        require require > 0, "positive";
    }
}

fn main() {
    let p = RequireParamParams { require: 2.0 };
    assert!(p.validate().is_ok());
}
